from rtsa.io import read_json
from rtsa.patients import patient_parameters, solve_patient, targets
from rtsa.runlog import logged

p = snakemake.params
with logged(snakemake.log[0]) as log:
    params = patient_parameters(read_json(snakemake.input.geometry), snakemake.input.geometry)
    log.info("%s: %s", snakemake.wildcards.shoulder, params or "fit did not converge: no state")
    table = solve_patient(
        snakemake.wildcards.shoulder, params, model_path=snakemake.input.model,
        trial_files=dict(zip(p.trials, snakemake.input.trials)), x_axis=p.x_axis, angles=p.angles,
        tolerance=p.tolerance, arm_bodies=p.arm_bodies, tab9=targets.MSK_MUSCLES.read(snakemake.input.muscles),
        tab10=targets.MSK_SEGMENTS.read(snakemake.input.segments), model=p.model, constants=p.constants,
        solver=p.solver, equilibrium_coordinates=p.equilibrium_coordinates, removed_muscles=p.removed_muscles,
        cor_carry_wraps=p.cor_carry_wraps, motions=p.motions, log=log)
    targets.SHOULDER_LOAD.write(table, snakemake.output[0])
    log.info("%d rows, %d not converged", len(table), int((~table["converged"].astype(bool)).sum()))
