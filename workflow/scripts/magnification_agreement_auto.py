from rtsa.magnification import auto_agreement_table, targets
from rtsa.runlog import logged

with logged(snakemake.log[0]) as log:
    per_image = targets.PER_IMAGE.read(snakemake.input.per_image)
    table = auto_agreement_table(per_image, snakemake.params.main_observer, snakemake.params.auto_observer,
                                 auto_enabled=snakemake.params.auto_enabled)
    for sentence in table["sentence"]:
        log.info("%s", sentence)
    targets.AGREEMENT_AUTO.write(table, snakemake.output[0])
