from rtsa.demo.generate import generate_geometry
from rtsa.runlog import logged
from rtsa.verification import drawn_ids, geometry_run, shoulder_rows, targets

with logged(snakemake.log[0]) as log:
    p = snakemake.params
    shoulder = snakemake.wildcards.shoulder
    if shoulder not in drawn_ids(snakemake.input.selection):
        raise ValueError(f"{snakemake.input.selection}: shoulder {shoulder!r} is not in the draw")
    run = geometry_run(p.settings, (snakemake.input.statistics or [None])[0], p.threshold_hu, radiograph_kw=p.radiograph)
    rows = shoulder_rows(dict(p.demo), int(p.seed), shoulder, list(p.grid), list(p.direction), run,
                         generate=generate_geometry, model_dir=p.model_dir, model_file=p.model_file,
                         clavicle_depth_mm=float(p.settings["parallax"]["clavicle_depth_mm"]))
    log.info("%s: centring errors\n%s", shoulder, rows.to_string())
    targets.CENTRING_SHOULDER.write(rows, snakemake.output[0])
