from pathlib import Path

from rtsa.msk import load_geometry, motions_table, targets
from rtsa.runlog import logged

with logged(snakemake.log[0]) as log:
    frames = {Path(f).stem: load_geometry(f).frames for f in snakemake.input}
    table = motions_table(frames, dict(snakemake.params.trials))
    targets.TAB08.write(table, snakemake.output[0])
    log.info("%d trials", len(table))
