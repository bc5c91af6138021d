from rtsa.runlog import logged
from rtsa.verification import select_job, targets

with logged(snakemake.log[0]) as log:
    # the config key of the draw's size, named when the sheet has too few shoulders
    key = "verification.n_shoulders" if snakemake.output[0] == targets.VER_SELECTION else "sensitivity.n_shoulders"
    selection = select_job(snakemake.input.sheet, snakemake.params.n, snakemake.params.seed, key=key)
    log.info("drew %s", ", ".join(f"{a}={b}" for a, b in zip(selection["label"], selection["shoulder_id"])))
    # the script makes both draws (checkpoints verification_selection, sensitivity_selection)
    table = next(t for t in (targets.VER_SELECTION, targets.SENS_SELECTION) if t == snakemake.output[0])
    table.write(selection, snakemake.output[0])
