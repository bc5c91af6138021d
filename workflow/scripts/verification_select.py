from rtsa.runlog import logged
from rtsa.verification import select_job, targets

with logged(snakemake.log[0]) as log:
    selection = select_job(snakemake.input.sheet, snakemake.params.n, snakemake.params.seed)
    log.info("drew %s", ", ".join(f"{a}={b}" for a, b in zip(selection["label"], selection["shoulder_id"])))
    # the script makes both draws (checkpoints verification_selection, sensitivity_selection)
    table = next(t for t in (targets.VER_SELECTION, targets.SENS_SELECTION) if t == snakemake.output[0])
    table.write(selection, snakemake.output[0])
