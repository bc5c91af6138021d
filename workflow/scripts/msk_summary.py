from rtsa.msk import load_summary, targets
from rtsa.runlog import logged

with logged(snakemake.log[0]) as log:
    summary = load_summary([targets.LOAD.read(f) for f in snakemake.input], snakemake.params.body_mass_kg)
    targets.SUMMARY.write(summary, snakemake.output[0])
    log.info("%d tables, %d frames not converged, %d frames with reserve flagged", len(summary),
             int(summary["not_converged"].sum()), int(summary["reserve_flagged"].sum()))
