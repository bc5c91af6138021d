import pandas as pd

from rtsa.msk import targets as msk_targets
from rtsa.runlog import logged
from rtsa.surgery import compare_loads, comparison_summary, targets

p = snakemake.params
with logged(snakemake.log[0]) as log:
    before = [msk_targets.LOAD.read(f) for f in snakemake.input.anatomical]
    summaries = []
    for state in ("no_rc", "rtsa"):
        after = [targets.LOAD.read(f) for f in snakemake.input[state]]
        comp = pd.concat([compare_loads(b, a, p.motions[b["trial"].iat[0]], state) for b, a in zip(before, after)],
                         ignore_index=True)
        targets.COMPARISON.write(comp, snakemake.output[state])
        summaries.append(comparison_summary(comp, p.angles, p.tolerance))
    summary = pd.concat(summaries, ignore_index=True)
    targets.COMPARISON_SUMMARY.write(summary, snakemake.output.summary)
    log.info("\n%s", summary.to_string())
