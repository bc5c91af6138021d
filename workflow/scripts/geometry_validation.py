from rtsa.geometry import VALIDATION_GROUPS, targets, validation_by_condition, validation_table
from rtsa.io import read_tsv
from rtsa.runlog import logged

with logged(snakemake.log[0]) as log:
    cohort = targets.COHORT.read(snakemake.input.cohort)
    truth = read_tsv(snakemake.input.truth, dtype={"shoulder_id": str})
    table = validation_table(cohort, truth)
    log.info("validation:\n%s", table[table.shoulder_id.str.startswith("summary")].to_string())
    targets.VALIDATION.write(table, snakemake.output.table)
    conditions = validation_by_condition(table, truth, VALIDATION_GROUPS)
    log.info("by condition:\n%s", conditions.to_string())
    targets.VALIDATION_CONDITIONS.write(conditions, snakemake.output.conditions)
