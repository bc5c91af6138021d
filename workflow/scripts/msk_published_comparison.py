from rtsa.msk import msk_rows, targets
from rtsa.runlog import logged

p = snakemake.params
with logged(snakemake.log[0]) as log:
    rows = msk_rows(list(snakemake.input), figure_trial=p.figure_trial, trials=p.trials,
                    reference_model=p.reference_model, body_mass_kg=p.body_mass_kg, published=p.published,
                    tolerance=p.tolerance)
    targets.PUBLISHED.write(rows, snakemake.output[0])
    log.info("%d findings, %d agree", len(rows), int((rows["agrees"] == "yes").sum()))
