import pandas as pd

from rtsa.runlog import logged
from rtsa.verification import growth_table, summary_table, targets

with logged(snakemake.log[0]) as log:
    long = pd.concat([targets.CENTRING_SHOULDER.read(p) for p in snakemake.input.shoulders], ignore_index=True)
    table = summary_table(long)
    log.info("centring sensitivity:\n%s", table.to_string())
    log.info("growth of the error with the centring difference [mm/mm], per-shoulder slopes:\n%s",
             growth_table(long).to_string())
    targets.CENTRING_LONG.write(long, snakemake.output.long)
    targets.CENTRING_TABLE.write(table, snakemake.output.table)
