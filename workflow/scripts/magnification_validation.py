from rtsa.io import read_tsv
from rtsa.magnification import conditions_table, targets, validation_table
from rtsa.runlog import logged

with logged(snakemake.log[0]) as log:
    per_image = targets.PER_IMAGE.read(snakemake.input.per_image)
    truth = read_tsv(snakemake.input.truth, dtype={"image_id": str})
    table = validation_table(per_image, truth)
    log.info("%s", table[table["row"] == "summary"].to_string())
    targets.VALIDATION.write(table, snakemake.output.table)
    autoread = targets.AUTOREAD.read(snakemake.input.autoread)
    conditions = conditions_table(autoread, per_image, truth, snakemake.params.auto_observer)
    log.info("automatic reading by condition:\n%s", conditions.to_string())
    targets.VALIDATION_CONDITIONS.write(conditions, snakemake.output.conditions)
