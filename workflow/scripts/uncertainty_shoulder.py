from rtsa.geometry import job_arguments
from rtsa.io import read_json, write_json
from rtsa.runlog import logged
from rtsa.uncertainty import Noise, Window, pooled_edge_sd, shoulder_uncertainty, targets

with logged(snakemake.log[0]) as log:
    cfg = snakemake.params.cfg
    row, settings, kw = job_arguments(snakemake.params, snakemake.input)
    edge_sd = cfg["edge_noise_mm"]
    if edge_sd is None:
        edge_sd = pooled_edge_sd(targets.EDGE_NOISE.read(snakemake.input.edge_noise), snakemake.input.edge_noise)
    noise = Noise(contour_mm=float(cfg["contour_noise_mm"]), edge_mm=float(edge_sd))
    window = Window(cfg["view_window_steps"], cfg["magnification_window_steps"], cfg["clavicle_window_steps"], cfg["jitter_grid"])
    log.info("%s: %d draws, noise %s, window %s", row["shoulder_id"], cfg["draws"], noise, window)
    out = shoulder_uncertainty(row, read_json(snakemake.input.geometry), settings, noise=noise, window=window,
                               draws=cfg["draws"], seed=cfg["seed"], components=cfg["components"],
                               level=cfg["level"], log=log, **kw)
    if out["skipped"]:
        log.info("skipped: %s", out["skipped"])
    else:
        log.info("warm start: %s; %d of %d draws usable; %.2f CPU s per draw; intervals %s", out["warm_start"],
                 out["draws_usable"], cfg["draws"], out["cpu_s_per_draw"], out["intervals"])
    write_json(out, snakemake.output[0])
