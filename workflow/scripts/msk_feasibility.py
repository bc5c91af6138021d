from rtsa.msk import MUSCLE_PARAMETER_SOURCES, feasibility, load_geometry, muscle_parameters, targets
from rtsa.runlog import logged

p = snakemake.params
with logged(snakemake.log[0]) as log:
    tab9 = {s: muscle_parameters(snakemake.input.model, snakemake.input.muscles, s) for s in MUSCLE_PARAMETER_SOURCES}
    geos = [load_geometry(f) for f in snakemake.input.geometry]
    out = feasibility(geos, tab9, targets.TAB10.read(snakemake.input.segments), list(p.models), p.constants, p.solver,
                      p.equilibrium_coordinates, p.arm_bodies)
    targets.FEASIBILITY.write(out, snakemake.output[0])
    for r in out[out["trial"] == "all"].itertuples():
        log.info("%s %s: %d of %d active frames infeasible without reserves", r.muscle_parameters, r.model,
                 r.infeasible, r.frames)
