import sys

from rtsa.report import targets
from rtsa.report.check import check_inputs, summary
from rtsa.runlog import logged

p = snakemake.params
with logged(snakemake.log[0]) as log:
    table = check_inputs(p.cfg, magnification=p.magnification, geometry=p.geometry)
    targets.CHECK.write(table, snakemake.output[0])
    text = summary(table) + f"\n  the table: {snakemake.output[0]}"
    log.info("%s", text)
    print(text, file=sys.stdout, flush=True)  # the summary on the terminal too
