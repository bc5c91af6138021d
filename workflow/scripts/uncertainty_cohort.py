from rtsa.geometry import targets as geometry_targets
from rtsa.io import read_json
from rtsa.runlog import logged
from rtsa.uncertainty import cohort_table, draw_cohorts, draw_statistics, interval_summary, targets

with logged(snakemake.log[0]) as log:
    cohort = geometry_targets.COHORT.read(snakemake.input.cohort)
    results = {}
    for path in snakemake.input.results:
        res = read_json(path)
        results[str(res["shoulder_id"])] = res
    components = snakemake.params.components
    method = targets.METHOD_ERROR.read(snakemake.input.method_error)  # an older table without dof is refused
    method_sd = dict(zip(method["component"].astype(str), method["rms_mm"].astype(float)))
    method_dof = dict(zip(method["component"].astype(str), method["dof"].astype(float)))
    table = cohort_table(cohort, results, components, snakemake.params.level, method_sd, method_dof,
                         coverage_factor_kind=snakemake.params.coverage_factor)
    stats = draw_statistics(cohort, draw_cohorts(cohort, results, components), snakemake.params.cohort)
    log.info("%d shoulders; t-tests across the draws:\n%s", len(table), stats.to_string())
    targets.COHORT.write(table, snakemake.output.cohort)
    targets.SUMMARY.write(interval_summary(table, results, components), snakemake.output.summary)
    targets.STATISTICS.write(stats, snakemake.output.statistics)
