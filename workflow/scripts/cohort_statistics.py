from rtsa.cohort import cohort_statistics, targets
from rtsa.runlog import logged

with logged(snakemake.log[0]) as log:
    cohort = targets.INPUT.read(snakemake.input.cohort)
    tables = cohort_statistics(cohort, snakemake.params.cfg, path=snakemake.input.cohort)
    for sentence in tables["statistics"]["sentence"]:
        log.info("%s", sentence)
    for key, table in (("statistics", targets.STATISTICS), ("tukey_indication", targets.TUKEY_INDICATION),
                       ("tukey_surgeon", targets.TUKEY_SURGEON), ("correlations", targets.CORRELATIONS),
                       ("fit_lines", targets.FIT_LINES)):
        table.write(tables[key], snakemake.output[key])
