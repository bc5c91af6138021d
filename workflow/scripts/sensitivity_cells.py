from rtsa.runlog import logged
from rtsa.verification import geometry_run, sensitivity_job, targets

with logged(snakemake.log[0]) as log:
    p = snakemake.params
    run = geometry_run(p.settings, (snakemake.input.statistics or [None])[0], p.threshold_hu, radiograph_kw=p.radiograph)
    cells = sensitivity_job(snakemake.input.sheet, snakemake.input.selection, snakemake.input.default,
                            snakemake.wildcards.shoulder, dict(p.grids), run, cache=p.cache)
    for analysis, path in zip(p.analyses, snakemake.output):
        targets.SENS_CELLS.write(cells[analysis], path)
        log.info("%s: %d rows -> %s", analysis, len(cells[analysis]), path)
