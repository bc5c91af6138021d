from rtsa.geometry import compare_search, job_arguments, targets
from rtsa.runlog import logged

with logged(snakemake.log[0]) as log:
    row, settings, kw = job_arguments(snakemake.params, snakemake.input)
    table = compare_search(row, ".", settings, **kw)
    log.info("\n%s", table.to_string())
    targets.SEARCH_CHECK.write(table, snakemake.output[0])
