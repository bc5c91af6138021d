# On demand (target `uncertainty`, beyond the thesis): each shoulder's measurement uncertainty by
# Monte Carlo over perturbed segmentations with warm-started refits (docs/uncertainty.md). One job
# per shoulder, so a cluster runs them side by side; in `all` and the document only with
# uncertainty.in_document.
UNC = uncertainty_targets
UNC_CFG = config["uncertainty"]


rule uncertainty_edge_noise:
    """The magnification observers' scatter about their fitted implant edges (the click noise)."""
    input:
        **UNC.edge_noise_inputs(config),
    output:
        report(UNC.EDGE_NOISE, caption="../report/uncertainty_edge_noise.rst", category="Uncertainty"),
    log:
        "logs/uncertainty/edge_noise.log",
    benchmark:
        "benchmarks/uncertainty/edge_noise.tsv"
    localrule: True
    threads: 1
    resources:
        mem_mb=RES.MEM_SMALL_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    params:
        **UNC.edge_noise_params(config),
    script:
        "../scripts/uncertainty_edge_noise.py"


rule uncertainty_shoulder:
    input:
        unpack(shoulder_inputs),
        geometry=UNC.SHOULDER_GEOMETRY,
        edge_noise=UNC.EDGE_NOISE,
    output:
        UNC.SHOULDER_JSON,
    log:
        "logs/uncertainty/{shoulder}.log",
    benchmark:
        "benchmarks/uncertainty/{shoulder}.tsv"
    threads: 1
    resources:
        mem_mb=RES.geometry_mem(RES.ct_input),
        runtime=RES.geometry_runtime(RES.ct_input, UNC.shoulder_seconds(config)),
    params:
        **GEOMETRY_RUN.params(),
        row=shoulder_row,
        cfg=UNC.shoulder_config(config),
    script:
        "../scripts/uncertainty_shoulder.py"


rule uncertainty_method_error:
    """The method's own error per component (uncertainty.method_error): from the virtual surgeries,
    whose truth the method constructs (zero displacement), never from the demo's ground truth."""
    input:
        **UNC.method_error_inputs(config),
    output:
        report(UNC.METHOD_ERROR, caption="../report/uncertainty_method_error.rst", category="Uncertainty"),
    log:
        "logs/uncertainty/method_error.log",
    benchmark:
        "benchmarks/uncertainty/method_error.tsv"
    localrule: True
    threads: 1
    resources:
        mem_mb=RES.MEM_SMALL_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    params:
        components=UNC_CFG["components"],
        kind=UNC_CFG["method_error"],
        analyses=UNC_CFG["method_error_analyses"],
    script:
        "../scripts/uncertainty_method_error.py"


rule uncertainty_cohort:
    input:
        cohort=UNC.GEOMETRY_COHORT,
        results=lambda wc: expand(UNC.SHOULDER_JSON, shoulder=geometry_included()),
        method_error=UNC.METHOD_ERROR,
    output:
        cohort=report(UNC.COHORT, caption="../report/uncertainty_cohort.rst", category="Uncertainty"),
        summary=report(UNC.SUMMARY, caption="../report/uncertainty_summary.rst", category="Uncertainty"),
        statistics=report(UNC.STATISTICS, caption="../report/uncertainty_statistics.rst", category="Uncertainty"),
    log:
        "logs/uncertainty/cohort.log",
    benchmark:
        "benchmarks/uncertainty/cohort.tsv"
    localrule: True
    threads: 1
    resources:
        mem_mb=RES.MEM_MEDIUM_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    params:
        components=UNC_CFG["components"],
        level=UNC_CFG["level"],
        coverage_factor=UNC_CFG["coverage_factor"],
        cohort=UNC.cohort_params(config),  # the cohort statistics' settings, keys sorted
    script:
        "../scripts/uncertainty_cohort.py"


rule uncertainty_validation:
    """Demo only: how often the intervals hold the true value (reads the demo's truth)."""
    input:
        cohort=UNC.COHORT,
        truth=data_source.DEMO_GEOMETRY_TRUTH,
    output:
        report(UNC.COVERAGE, caption="../report/uncertainty_coverage.rst", category="Validation"),
    log:
        "logs/uncertainty/validation.log",
    benchmark:
        "benchmarks/uncertainty/validation.tsv"
    localrule: True
    threads: 1
    resources:
        mem_mb=RES.MEM_MEDIUM_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    params:
        components=UNC_CFG["components"],
        level=UNC_CFG["level"],
        coverage_factor=UNC_CFG["coverage_factor"],
    script:
        "../scripts/uncertainty_validation.py"


# a study without geometry data (and no data.geometry.demo) leaves the stage out (rtsa.source)
if data_source.stage_runs(config, "uncertainty"):
    register(outputs=UNC.all_outputs(config))
