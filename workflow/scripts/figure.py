from pathlib import Path

from rtsa.figures.registry import render
from rtsa.runlog import logged

p = snakemake.params
with logged(snakemake.log[0]) as log:
    stem = str(Path(snakemake.output[0]).with_suffix(""))  # save() writes every configured format
    inputs = {name: getattr(snakemake.input, name) for name in snakemake.input.keys()}
    inputs = {name: ([v] if isinstance(v, str) else list(v)) if name in p.lists else str(v) for name, v in inputs.items()}
    log.info("wrote %s", render(p.draw, inputs, p.kwargs, p.dtypes, stem, p.style))
