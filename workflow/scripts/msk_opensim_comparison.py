from rtsa.msk import comparison_study, targets
from rtsa.runlog import logged

p = snakemake.params
with logged(snakemake.log[0]) as log:
    tables, summary = comparison_study(
        snakemake.input.model, dict(zip(p.trials, snakemake.input.geometry)), snakemake.input.muscles,
        snakemake.input.segments, p.model_name, p.constants, p.solver, p.equilibrium_coordinates,
        p.arm_bodies, convergence=p.convergence, max_frames=p.max_frames or None, workdir=p.workdir)
    for trial, out in zip(p.trials, snakemake.output.frames):
        targets.OPENSIM_FRAMES.write(tables[trial], out)
    targets.OPENSIM_COMPARISON.write(summary, snakemake.output.summary)
    for _, r in summary.iterrows():
        log.info("%s: |R| RMS diff %.1f N (%.1f %% of peak), deltoid RMS diff %.1f N; OpenSim SO %.1f ms/frame, "
                 "ours %.2f ms/frame", r.trial, r.R_N_rms_diff, 100 * r.R_N_rms_rel_to_peak,
                 r.F_DeltoideusScapula_M_rms_diff, r.osim_so_ms_per_frame, r.ours_ms_per_frame)
