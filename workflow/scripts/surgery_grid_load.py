from rtsa.msk import load_geometry
from rtsa.msk import targets as msk_targets
from rtsa.runlog import logged
from rtsa.surgery import grid_load, targets

p = snakemake.params
with logged(snakemake.log[0]) as log:
    geos = [load_geometry(f) for f in snakemake.input.geometry]
    table = grid_load(geos, msk_targets.TAB09.read(snakemake.input.muscles), msk_targets.TAB10.read(snakemake.input.segments), p.model,
                      p.constants, p.solver, p.equilibrium_coordinates, p.arm_bodies,
                      targets.STATES.read(snakemake.input.states), p.motions)
    targets.GRID_TRIAL_LOAD.write(table, snakemake.output[0])
    log.info("%d geometry files, %d rows, %d not converged", len(geos), len(table),
             int((~table["converged"].astype(bool)).sum()))
