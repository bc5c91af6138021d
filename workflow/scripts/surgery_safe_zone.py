import pandas as pd

from rtsa.runlog import logged
from rtsa.surgery import safe_zone, targets

with logged(snakemake.log[0]) as log:
    grid = pd.concat([targets.GRID_TRIAL_LOAD.read(f) for f in snakemake.input.loads], ignore_index=True)
    targets.GRID_LOAD.write(grid, snakemake.output.grid)
    table = safe_zone(grid)
    targets.SAFE_ZONE.write(table, snakemake.output.safe_zone)
    log.info("\n%s", table.to_string())
