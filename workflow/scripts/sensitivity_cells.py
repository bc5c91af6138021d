from rtsa.io.tables import write_tsv
from rtsa.runlog import logged
from rtsa.verification.sensitivity import analysis_job
from rtsa.verification.selection import geometry_run

with logged(snakemake.log[0]) as log:
    p = snakemake.params
    run = geometry_run(p.settings, (snakemake.input.statistics or [None])[0], p.threshold_hu, radiograph_kw=p.radiograph)
    cells = analysis_job(snakemake.input.sheet, snakemake.input.selection, snakemake.input.default,
                         snakemake.wildcards.shoulder, snakemake.wildcards.analysis, snakemake.params.values, run,
                         cache=snakemake.params.cache)
    write_tsv(cells, snakemake.output[0])
