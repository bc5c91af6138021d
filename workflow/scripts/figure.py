import logging
import time
from pathlib import Path

from rtsa.figures import render
from rtsa.runlog import logged

p = snakemake.params
with logged(snakemake.log[0]) as log:
    logging.getLogger("fontTools").setLevel(logging.WARNING)  # matplotlib's font subsetting, per glyph table
    for spec in p.figures:  # every figure of the stage (rtsa.figures.registry.job_spec)
        t0 = time.process_time()
        # save() writes every configured format next to the first
        stem = str(Path(getattr(snakemake.output, spec["stem"])[0]).with_suffix(""))
        inputs = {name: getattr(snakemake.input, key) for name, key in spec["inputs"].items()}
        inputs = {name: ([v] if isinstance(v, str) else list(v)) if name in spec["lists"] else str(v)
                  for name, v in inputs.items()}
        written = render(spec["draw"], inputs, spec["kwargs"], spec["tables"], stem, p.style)
        log.info("wrote %s (%.2f s CPU)", ", ".join(map(str, written)), time.process_time() - t0)
