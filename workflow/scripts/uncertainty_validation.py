from rtsa.io import read_tsv
from rtsa.runlog import logged
from rtsa.uncertainty import coverage_table, targets

with logged(snakemake.log[0]) as log:
    cohort = targets.COHORT.read(snakemake.input.cohort)
    truth = read_tsv(snakemake.input.truth, dtype={"shoulder_id": str})
    table = coverage_table(cohort, truth, snakemake.params.components, snakemake.params.level,
                           coverage_factor_kind=snakemake.params.coverage_factor)
    log.info("coverage:\n%s", table.to_string())
    targets.COVERAGE.write(table, snakemake.output[0])
