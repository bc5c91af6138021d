from rtsa.magnification import icc_table, targets
from rtsa.runlog import logged

with logged(snakemake.log[0]) as log:
    per_image = targets.PER_IMAGE.read(snakemake.input.per_image)
    table = icc_table(per_image, snakemake.params.main_observer, snakemake.params.include_main,
                      not_raters=(snakemake.params.auto_observer,))
    log.info("%s", table.iloc[0]["sentence"])
    targets.ICC.write(table, snakemake.output[0])
