from rtsa.runlog import logged
from rtsa.verification import sensitivity_table_job, targets

with logged(snakemake.log[0]) as log:
    long, printed = sensitivity_table_job(snakemake.input.cells, snakemake.input.selection,
                                          snakemake.wildcards.analysis, snakemake.params.values)
    log.info("\n%s", printed.to_string(index=False))
    targets.SENS_LONG.write(long, snakemake.output.long)
    targets.SENS_TABLE.write(printed, snakemake.output.printed)
