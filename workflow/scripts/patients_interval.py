import pandas as pd

from rtsa.io import read_json
from rtsa.patients import corner_interval, geometry_box, patient_parameters, solve_patient, targets
from rtsa.runlog import logged

p = snakemake.params
sid = snakemake.wildcards.shoulder
with logged(snakemake.log[0]) as log:
    exact = targets.SHOULDER_LOAD.read(snakemake.input.load)
    cohort = targets.UNCERTAINTY_COHORT.read(snakemake.input.intervals).set_index("shoulder_id", drop=False)
    params = patient_parameters(read_json(snakemake.input.geometry), snakemake.input.geometry)
    if params is None or sid not in cohort.index or exact.empty:
        table = pd.DataFrame(columns=targets.SHOULDER_INTERVAL.columns)
        log.info("%s: no interval (fit not converged or not in the uncertainty cohort)", sid)
    else:
        box = geometry_box(cohort.loc[sid], snakemake.input.intervals)
        log.info("%s: geometry box %s", sid, box)
        tab9, tab10 = targets.MSK_MUSCLES.read(snakemake.input.muscles), targets.MSK_SEGMENTS.read(snakemake.input.segments)

        def solve(corner):
            return solve_patient(sid, corner, model_path=snakemake.input.model,
                                 trial_files=dict(zip(p.trials, snakemake.input.trials)), x_axis=p.x_axis,
                                 angles=p.angles, tolerance=p.tolerance, arm_bodies=p.arm_bodies, tab9=tab9,
                                 tab10=tab10, model=p.model, constants=p.constants, solver=p.solver,
                                 equilibrium_coordinates=p.equilibrium_coordinates,
                                 removed_muscles=p.removed_muscles, cor_carry_wraps=p.cor_carry_wraps,
                                 motions=p.motions)

        table = corner_interval(sid, exact, box, solve)
    targets.SHOULDER_INTERVAL.write(table, snakemake.output[0])
    log.info("%d rows", len(table))
