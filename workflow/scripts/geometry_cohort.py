from rtsa.geometry import cohort_tables, targets
from rtsa.io import read_json
from rtsa.runlog import logged

with logged(snakemake.log[0]) as log:
    sheet = targets.SHEET.read(snakemake.input.sheet)
    sheet["exclusion_reason"] = sheet["exclusion_reason"].fillna("")
    results = {}
    for path in snakemake.input.results:
        res = read_json(path)
        results[res["shoulder_id"]] = res
    cohort, exclusions = cohort_tables(sheet, results)
    log.info("%d shoulders in the cohort, %d exclusions", len(cohort), len(exclusions))
    targets.COHORT.write(cohort, snakemake.output.cohort)
    targets.EXCLUSIONS.write(exclusions, snakemake.output.exclusions)
