# Stage 2: per-shoulder geometry from CT and radiographs (thesis 4.2.3-4.2.10, 5.2; docs/geometry.md).
# One job per shoulder (results/geometry/{shoulder}/), so editing one shoulder's segmentation
# re-runs that shoulder and the cohort tables only.
# Every job that runs the method passes the one GEOMETRY_RUN (common.smk): settings, CT threshold,
# DICOM spacing, the magnification statistics when the config leaves the scan range empty.
GEO = geometry_targets
try:
    GEO_SHEET_IN = geometry_targets.sheet_input(config)
except FileNotFoundError as exc:
    raise WorkflowError(str(exc))


wildcard_constraints:
    shoulder="[A-Za-z0-9_.-]+",


checkpoint geometry_sheet:
    input:
        sheet=GEO_SHEET_IN,
    output:
        GEO.SHEET,
    log:
        "logs/geometry/sheet.log",
    benchmark:
        "benchmarks/geometry/sheet.tsv"
    localrule: True
    threads: 1
    resources:
        mem_mb=RES.MEM_SMALL_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    params:
        root=lambda wc, input: GEO.sheet_root(config, input.sheet),
        plausibility=GEO.sheet_params(config),  # the ranges it checks, keys sorted
    script:
        "../scripts/geometry_sheet.py"


rule geometry_shoulder:
    input:
        unpack(shoulder_inputs),
    output:
        json=GEO.SHOULDER_JSON,
        stl=GEO.SHOULDER_STL,
    log:
        "logs/geometry/{shoulder}.log",
    benchmark:
        "benchmarks/geometry/{shoulder}.tsv"
    priority: RES.PRIORITY_CRITICAL_PATH
    group:
        RES.GROUP_SHOULDER
    threads: 1
    resources:
        mem_mb=RES.geometry_mem(RES.ct_input),
        runtime=RES.geometry_runtime(RES.ct_input, RES.GEOMETRY_SHOULDER_S),
    params:
        **GEOMETRY_RUN.params(),
        row=shoulder_row,
    script:
        "../scripts/geometry_shoulder.py"


rule geometry_search_check:
    """The first included shoulder with the pruned and with the exhaustive search."""
    input:
        unpack(shoulder_inputs),
    output:
        report(GEO.SEARCH_CHECK, caption="../report/geometry_search_check.rst", category="Validation"),
    log:
        "logs/geometry/search_check.log",
    benchmark:
        "benchmarks/geometry/search_check.tsv"
    threads: 1
    resources:
        mem_mb=RES.geometry_mem(RES.ct_input),
        runtime=RES.geometry_runtime(RES.ct_input, RES.GEOMETRY_SEARCH_CHECK_S),
    params:
        **GEOMETRY_RUN.params(),
        row=shoulder_row,
    script:
        "../scripts/geometry_search_check.py"


rule geometry_cohort:
    input:
        sheet=GEO.SHEET,
        results=lambda wc: expand(GEO.SHOULDER_JSON, shoulder=geometry_included()),
    output:
        cohort=report(GEO.COHORT, caption="../report/geometry_cohort.rst", category="5.2 Geometry"),
        exclusions=report(GEO.EXCLUSIONS, caption="../report/geometry_exclusions.rst", category="5.2 Geometry"),
    log:
        "logs/geometry/cohort.log",
    benchmark:
        "benchmarks/geometry/cohort.tsv"
    priority: RES.PRIORITY_CRITICAL_PATH
    localrule: True
    threads: 1
    resources:
        mem_mb=RES.MEM_MEDIUM_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    script:
        "../scripts/geometry_cohort.py"


rule geometry_validation:
    input:
        cohort=GEO.COHORT,
        truth=data_source.DEMO_GEOMETRY_TRUTH,
    output:
        table=report(GEO.VALIDATION, caption="../report/geometry_validation.rst", category="Validation"),
        conditions=report(
            GEO.VALIDATION_CONDITIONS,
            caption="../report/geometry_validation_conditions.rst",
            category="Validation",
        ),
    log:
        "logs/geometry/validation.log",
    benchmark:
        "benchmarks/geometry/validation.tsv"
    localrule: True
    threads: 1
    resources:
        mem_mb=RES.MEM_MEDIUM_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    script:
        "../scripts/geometry_validation.py"


# The per-shoulder gallery (shoulder complex, thesis Fig. 48/49) in one job: Python and matplotlib
# start once for every shoulder. Its file names depend on the checked sheet (a checkpoint), so the
# job declares the folder (one file per shoulder and format, each in `snakemake --report` through
# `patterns`) and the index table naming the files. Drawn from the geometry.json files only: a
# `figures` style change re-draws the gallery, nothing of the geometry.
rule geometry_gallery:
    input:
        lambda wc: expand(GEO.SHOULDER_JSON, shoulder=geometry_included()),
    output:
        gallery=report(
            directory(GEO.GALLERY),
            patterns=GEO.gallery_patterns(config),
            caption="../report/geometry_shoulder_complex.rst",
            category="5.2 Geometry",
            subcategory="Shoulder complex",
        ),
        index=GEO.FIGURE_INDEX,
    log:
        "logs/figures/geometry_gallery.log",
    benchmark:
        "benchmarks/figures/geometry_gallery.tsv"
    # no `group:` - behind a checkpoint (rtsa.resources, "groups"); it is one job anyway
    priority: RES.PRIORITY_LONG_FIGURES
    threads: 1
    resources:
        mem_mb=RES.MEM_SMALL_MB,
        runtime=RES.figures_runtime,
    params:
        stem=lambda wc: GEO.SHOULDER_FIGURE,  # a function: its {shoulder} is not a wildcard of the job
        style=data_source.canonical(config["figures"]),  # keys sorted
    script:
        "../scripts/geometry_gallery.py"


# a study without geometry data (and no data.geometry.demo) leaves the stage out (rtsa.source)
if data_source.stage_runs(config, "geometry"):
    register(outputs=GEO.outputs(config), raw=GEO.raw_inputs(config))
