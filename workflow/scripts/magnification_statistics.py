from rtsa.magnification import study_statistics, targets
from rtsa.runlog import logged

with logged(snakemake.log[0]) as log:
    cohort = targets.COHORT.read(snakemake.input.cohort)
    table, lines = study_statistics(cohort, snakemake.params.alpha, snakemake.params.min_df)
    for sentence in table["sentence"]:
        log.info("%s", sentence)
    targets.STATISTICS.write(table, snakemake.output.statistics)
    targets.FIT_LINES.write(lines, snakemake.output.lines)
