from pathlib import Path

import pandas as pd

from rtsa.figures import gallery
from rtsa.geometry import targets
from rtsa.io import staged_folder
from rtsa.runlog import logged

folder = Path(snakemake.output.gallery)
stem = Path(snakemake.params.stem)
if stem.parent != folder:
    raise ValueError(f"the gallery's figures ({stem}) must lie in its folder output {folder}")
with logged(snakemake.log[0]) as log:
    with staged_folder(folder.parent, [folder.name]) as tmp:
        (tmp / folder.name).mkdir()  # also for a cohort without shoulders
        written = gallery(list(snakemake.input), str(tmp / folder.name / stem.name), snakemake.params.style)
    rows = [(sid, str(folder / Path(f).name)) for sid, files in written.items() for f in files]
    targets.FIGURE_INDEX.write(pd.DataFrame(rows, columns=targets.FIGURE_INDEX.columns), snakemake.output.index)
    log.info("%d shoulders, %d figure files in %s", len(written), len(rows), folder)
