from rtsa.msk import ModelState, Poser, read_mot, save_geometry
from rtsa.runlog import logged
from rtsa.surgery import export_at_angles, register_edits, state_edits, targets

p = snakemake.params
register_edits()  # the model edits of the grid's states
with logged(snakemake.log[0]) as log:
    states = targets.STATES.read(snakemake.input.states)
    trial_file = dict(zip(list(p.x_axis), snakemake.input.trials))  # same order as the rule's trials
    motions = {t: read_mot(f) for t, f in trial_file.items() if t in {trial for _, trial in p.jobs}}
    posers = {}
    for (name, trial), out in zip(p.jobs, snakemake.output):
        if name not in posers:
            state = ModelState(name, state_edits(states, name, snakemake.input.states))
            posers = {name: Poser(snakemake.input.model, p.arm_bodies, model_state=state)}
        geo = export_at_angles(snakemake.input.model, posers[name].model_state, trial_file[trial],
                               x_axis=p.x_axis[trial], angles=p.angles, tolerance=p.tolerance,
                               arm_bodies=p.arm_bodies, poser=posers[name], motion=motions[trial])
        save_geometry(geo, out)
        log.info("%s %s: x = %s", name, trial, geo.frames["x"].round(2).tolist())
