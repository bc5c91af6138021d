from rtsa.geometry import checked_sheet, targets
from rtsa.runlog import logged

with logged(snakemake.log[0]) as log:
    sheet = checked_sheet(snakemake.input.sheet, snakemake.params.root,
                          plausibility=snakemake.params.plausibility)
    log.info("%d shoulders, %d flagged in the sheet", len(sheet), int(sheet["excluded"].sum()))
    targets.SHEET.write(sheet, snakemake.output[0])
