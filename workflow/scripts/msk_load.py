from rtsa.msk import load_geometry, solve_load, targets
from rtsa.runlog import logged

# One job solves every muscle model of params.models on each geometry of input.geometry (one
# (state, trial) of params.jobs each) and writes the tables params.tables names (the rule's outputs;
# a load table's contract, patterned: rtsa.msk.targets.LOAD or the surgery stage's).
p = snakemake.params
outputs = set(snakemake.output)
with logged(snakemake.log[0]) as log:
    tab9, tab10 = targets.TAB09.read(snakemake.input.muscles), targets.TAB10.read(snakemake.input.segments)
    for (state, trial), path in zip(p.jobs, snakemake.input.geometry, strict=True):
        geo = load_geometry(path)
        for model in p.models:
            results = solve_load(geo, tab9, tab10, model, p.constants, p.solver, p.equilibrium_coordinates,
                                 p.arm_bodies)
            for mode, res in results.items():
                out = p.tables.format(state=state, model=model, trial=trial, mode=mode)
                if out not in outputs:
                    raise ValueError(f"{out} is not an output of this job ({sorted(outputs)})")
                out.write(res.table)
                t = res.table
                log.info("%s %s %s %s: %d frames, %d not converged, max residual %.3g N m, %.2f ms/frame (CPU %.2f)",
                         state, trial, model, mode, res.frames, int((~t["converged"]).sum()), t["residual_Nm"].max(),
                         1000 * res.seconds / max(res.frames, 1), t["solve_cpu_ms"].mean())
