from rtsa.msk import ModelState, export_state_trial, save_geometry
from rtsa.runlog import logged
from rtsa.surgery import register_edits, state_edits
from rtsa.surgery import targets as surgery_targets

# One job exports one or more (state, trial) pairs (params.jobs, in the order of input.trials and
# the outputs): msk_geometry one, surgery_geometry every full-trial state of the RTSA stage.
p = snakemake.params
register_edits()  # the model edits of the states (the msk stage has none of its own)
with logged(snakemake.log[0]) as log:
    # the msk stage's states are edit lists in the config; the RTSA stage's come from its states table
    table = surgery_targets.STATES.read(snakemake.input.states) if "states" in snakemake.input.keys() else None
    for (name, trial), mot, out in zip(p.jobs, snakemake.input.trials, snakemake.output, strict=True):
        edits = state_edits(table, name, snakemake.input.states) if table is not None else list(p.edits[name])
        state = ModelState(name, edits)
        timing = {}
        geo = export_state_trial(snakemake.input.model, state, mot, x_axis=p.x_axis[trial],
                                 step=p.step[trial], arm_bodies=p.arm_bodies, max_frames=p.max_frames or None,
                                 timing=timing, coordinate_margin_deg=p.coordinate_margin_deg)
        save_geometry(geo, out)
        log.info("state %s trial %s: %d frames (%s %.1f..%.1f), %d muscles, export %.2f ms/frame (CPU %.2f ms/frame)",
                 state.name, trial, geo.n_frames, p.x_axis[trial], geo.frames["x"].min(),
                 geo.frames["x"].max(), len(geo.muscles), 1000 * timing["seconds"] / max(timing["frames"], 1),
                 1000 * timing["cpu_seconds"] / max(timing["frames"], 1))
