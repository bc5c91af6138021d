import pandas as pd

from rtsa.patients import (exact_vs_grid, loads_table, sentences_table, shortcut_sentence, statistics_table,
                           summary_table, targets)
from rtsa.runlog import logged

p = snakemake.params
out = snakemake.output
with logged(snakemake.log[0]) as log:
    grid = targets.GRID_LOAD.read(snakemake.input.grid)
    cohort = targets.GEOMETRY_COHORT.read(snakemake.input.cohort)
    shoulders = [targets.SHOULDER_LOAD.read(f) for f in snakemake.input.shoulders]
    intervals = [targets.SHOULDER_INTERVAL.read(f) for f in snakemake.input.intervals]
    loads = loads_table(shoulders, grid, cohort, p.body_mass_kg,
                        intervals=pd.concat(intervals, ignore_index=True) if intervals else None)
    targets.LOADS.write(loads, out.loads)
    comparison = exact_vs_grid(loads, grid)
    targets.EXACT_VS_GRID.write(comparison, out.exact_vs_grid)
    summary = summary_table(loads, comparison)
    targets.SUMMARY.write(summary, out.summary)
    statistics = statistics_table(loads, cohort, p.cohort, p.posture, targets.STATISTICS.columns)
    targets.STATISTICS.write(statistics, out.statistics)
    sentences = sentences_table(summary, statistics, shortcut_sentence(summary, p.posture["mode"]), p.posture)
    targets.SENTENCES.write(sentences, out.sentences)
    log.info("\n%s\n%s", summary.to_string(), "\n".join(sentences["sentence"]))
