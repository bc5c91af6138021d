from rtsa.patients import exact_vs_grid, loads_table, shortcut_sentence, summary_table, targets
from rtsa.runlog import logged

with logged(snakemake.log[0]) as log:
    grid = targets.GRID_LOAD.read(snakemake.input.grid)
    shoulders = [targets.SHOULDER_LOAD.read(f) for f in snakemake.input.shoulders]
    loads = loads_table(shoulders, grid, targets.GEOMETRY_COHORT.read(snakemake.input.cohort),
                        snakemake.params.body_mass_kg)
    targets.LOADS.write(loads, snakemake.output.loads)
    comparison = exact_vs_grid(loads, grid)
    targets.EXACT_VS_GRID.write(comparison, snakemake.output.exact_vs_grid)
    summary = summary_table(loads, comparison)
    targets.SUMMARY.write(summary, snakemake.output.summary)
    log.info("\n%s\n%s", summary.to_string(), shortcut_sentence(summary))
