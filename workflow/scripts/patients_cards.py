from pathlib import Path

import pandas as pd

from rtsa.io import staged_folder
from rtsa.patients import links_text, targets, write_cards
from rtsa.runlog import logged

p = snakemake.params
out = snakemake.output
with logged(snakemake.log[0]) as log:
    loads = targets.LOADS.read(snakemake.input.loads)
    cohort = targets.GEOMETRY_COHORT.read(snakemake.input.cohort)
    ids = sorted(loads["shoulder_id"].unique())
    intervals = targets.UNCERTAINTY_COHORT.read(snakemake.input.intervals[0]) if snakemake.input.intervals else None
    with staged_folder(out.cards, [f"{s}.html" for s in ids]) as tmp:
        index = write_cards(loads, targets.EXACT_VS_GRID.read(snakemake.input.exact_vs_grid),
                            targets.GRID_LOAD.read(snakemake.input.grid), cohort, tmp, gallery=p.gallery,
                            posture=p.posture, intervals=intervals)
    index["file"] = [str(Path(out.cards) / Path(f).name) for f in index["file"]]
    targets.CARDS.write(index, out.index)
    targets.CARD_LINKS.write(pd.DataFrame([{"name": "cards", "text": links_text(index, p.document_dir)}]), out.links)
    log.info("%d cards", len(index))
