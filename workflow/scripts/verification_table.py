from rtsa.io import read_json
from rtsa.runlog import logged
from rtsa.verification import tab2_sentence, targets, virtual_surgery_table

with logged(snakemake.log[0]) as log:
    table = virtual_surgery_table([read_json(p)["record"] for p in snakemake.input.shoulders])
    log.info("%s", tab2_sentence(table))
    targets.VIRTUAL_SURGERY.write(table, snakemake.output[0])
