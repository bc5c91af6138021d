import sys

from rtsa.report import check_inputs, check_summary, targets
from rtsa.runlog import logged

p = snakemake.params
with logged(snakemake.log[0]) as log:
    table = check_inputs(p.cfg, magnification=p.sources["magnification"], geometry=p.sources["geometry"])
    targets.CHECK.write(table, snakemake.output[0])
    text = check_summary(table) + f"\n  the table: {snakemake.output[0]}"
    log.info("%s", text)
    print(text, file=sys.stdout, flush=True)  # the summary on the terminal too
