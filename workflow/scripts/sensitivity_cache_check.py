import pandas as pd

from rtsa.runlog import logged
from rtsa.verification import drawn_ids, geometry_run, sensitivity_cache_check, targets

with logged(snakemake.log[0]) as log:
    p = snakemake.params
    run = geometry_run(p.settings, (snakemake.input.statistics or [None])[0], p.threshold_hu, radiograph_kw=p.radiograph)
    sid = drawn_ids(snakemake.input.selection)[0]
    rows = []
    for analysis, cells in zip(snakemake.params.analyses, snakemake.input.cells):
        rows.append(sensitivity_cache_check(snakemake.input.sheet, snakemake.input.selection,
                                            snakemake.input.defaults[0], cells, sid, analysis,
                                            snakemake.params.grids[analysis], run))
        log.info("%s", rows[-1])
    targets.CACHE_CHECK.write(pd.DataFrame(rows), snakemake.output[0])
