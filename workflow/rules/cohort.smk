# Rules of the cohort-statistics stage (thesis 4.7, 5.2; see docs/cohort.md).
# Input: the geometry stage's cohort table (contract in docs/cohort.md).

COHORT = cohort_targets


rule cohort_statistics:
    input:
        cohort=COHORT.INPUT,
    output:
        statistics=report(COHORT.STATISTICS, caption="../report/cohort_statistics.rst", category="5.2 Geometry"),
        tukey_indication=report(COHORT.TUKEY_INDICATION, caption="../report/cohort_tukey.rst", category="5.2 Geometry"),
        tukey_surgeon=report(COHORT.TUKEY_SURGEON, caption="../report/cohort_tukey.rst", category="5.2 Geometry"),
        correlations=report(COHORT.CORRELATIONS, caption="../report/cohort_correlations.rst", category="5.2 Geometry"),
        fit_lines=COHORT.FIT_LINES,
    log:
        "logs/cohort/statistics.log",
    benchmark:
        "benchmarks/cohort/statistics.tsv"
    priority: RES.PRIORITY_CRITICAL_PATH  # the RTSA stage (surgery_states) reads these statistics
    localrule: True
    threads: 1
    resources:
        mem_mb=RES.MEM_MEDIUM_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    params:
        cfg=COHORT.statistics_params(config),  # its own settings only, keys sorted
    script:
        "../scripts/cohort_statistics.py"


# a study without geometry data (and no data.geometry.demo) leaves the stage out (rtsa.source)
if data_source.stage_runs(config, "cohort"):
    register(outputs=COHORT.outputs(config))
