from rtsa.io.tables import read_tsv
from rtsa.msk.geometry import export_state_trial
from rtsa.msk.io import save_geometry
from rtsa.msk.states import ModelState
from rtsa.runlog import logged
from rtsa.surgery.states import state_edits

p = snakemake.params
with logged(snakemake.log[0]) as log:
    name = snakemake.wildcards.state
    # the msk stage's states are edit lists in the config; the RTSA stage's come from its states table
    if "states" in snakemake.input.keys():
        edits = state_edits(read_tsv(snakemake.input.states), name, snakemake.input.states)
    else:
        edits = list(p.edits)
    state = ModelState(name, edits)
    timing = {}
    geo = export_state_trial(snakemake.input.model, state, snakemake.input.trial, x_axis=p.x_axis,
                             step=p.step, arm_bodies=p.arm_bodies, max_frames=p.max_frames or None,
                             timing=timing, coordinate_margin_deg=p.coordinate_margin_deg)
    save_geometry(geo, snakemake.output[0])
    log.info("state %s trial %s: %d frames (%s %.1f..%.1f), %d muscles, export %.2f ms/frame (CPU %.2f ms/frame)",
             state.name, snakemake.wildcards.trial, geo.n_frames, p.x_axis, geo.frames["x"].min(),
             geo.frames["x"].max(), len(geo.muscles), 1000 * timing["seconds"] / max(timing["frames"], 1),
             1000 * timing["cpu_seconds"] / max(timing["frames"], 1))
