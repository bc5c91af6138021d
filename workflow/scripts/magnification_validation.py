from rtsa.io import read_tsv, write_tsv
from rtsa.magnification import conditions_table, validation_table
from rtsa.runlog import logged

with logged(snakemake.log[0]) as log:
    per_image = read_tsv(snakemake.input.per_image, dtype={"image_id": str, "observer": str})
    truth = read_tsv(snakemake.input.truth, dtype={"image_id": str})
    table = validation_table(per_image, truth)
    log.info("%s", table[table["row"] == "summary"].to_string())
    write_tsv(table, snakemake.output.table)
    autoread = read_tsv(snakemake.input.autoread, dtype={"image_id": str})
    conditions = conditions_table(autoread, per_image, truth, snakemake.params.auto_observer)
    log.info("automatic reading by condition:\n%s", conditions.to_string())
    write_tsv(conditions, snakemake.output.conditions)
