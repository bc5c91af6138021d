from rtsa.io.tables import read_tsv
from rtsa.msk.geometry import export_state_trial
from rtsa.msk.io import save_geometry
from rtsa.msk.states import ModelState
from rtsa.runlog import logged
from rtsa.surgery.states import state_edits

p = snakemake.params
with logged(snakemake.log[0]) as log:
    name = snakemake.wildcards.sstate
    state = ModelState(name, state_edits(read_tsv(snakemake.input.states), name, snakemake.input.states))
    timing = {}
    geo = export_state_trial(snakemake.input.model, state, snakemake.input.trial, x_axis=p.x_axis, step=p.step,
                             arm_bodies=p.arm_bodies, max_frames=p.max_frames or None, timing=timing)
    save_geometry(geo, snakemake.output[0])
    log.info("state %s trial %s: %d frames, %d muscles, export %.2f ms/frame", name, snakemake.wildcards.trial,
             geo.n_frames, len(geo.muscles), 1000 * timing["seconds"] / max(timing["frames"], 1))
