from rtsa.geometry import targets, validation_table
from rtsa.io import read_tsv
from rtsa.runlog import logged

with logged(snakemake.log[0]) as log:
    cohort = targets.COHORT.read(snakemake.input.cohort)
    truth = read_tsv(snakemake.input.truth, dtype={"shoulder_id": str})
    table = validation_table(cohort, truth)
    log.info("validation:\n%s", table[table.shoulder_id.str.startswith("summary")].to_string())
    targets.VALIDATION.write(table, snakemake.output[0])
