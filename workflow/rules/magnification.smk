# Stage 1: radiographic magnification from DICOM and edge annotations (thesis 4.1, 5.1).

MAG = magnification_targets
try:
    MAG_IN = magnification_targets.inputs(config)
except FileNotFoundError as exc:
    raise WorkflowError(str(exc))
MAG_CFG = config["magnification"]


rule magnification_autoread:
    input:
        sheet=MAG_IN["sheet"],
        images=MAG_IN["images"],
    output:
        table=report(MAG.AUTOREAD, caption="../report/magnification_autoread.rst", category="5.1 Magnification"),
        annotations=directory(MAG.AUTO_ANNOTATIONS),
    log:
        "logs/magnification/autoread.log",
    benchmark:
        "benchmarks/magnification/autoread.tsv"
    threads: 1
    resources:
        # demo: 286 MB, 61 s for 95 whole films (2667 x 1945; 0.4 s CPU each to decode and read,
        # tools/benchmark_autoread.py) on two loaded cores
        mem_mb=RES.MEM_LARGE_MB,
        runtime=RES.RUNTIME_MEDIUM_MIN,
    params:
        images_root=lambda wc, input: MAG.images_root(config, input.sheet, input.images),
        cfg=MAG.autoread_params(config),  # its own settings only: another key's change does not re-run it
    script:
        "../scripts/magnification_autoread.py"


rule magnification_measure:
    input:
        **MAG.auto_inputs(config),
        sheet=MAG_IN["sheet"],
        images=MAG_IN["images"],
        annotations=MAG_IN["annotations"],
        # the automatic reader's annotations, unless it is switched off (magnification.autoread.enabled)
    output:
        per_image=MAG.PER_IMAGE,
        exclusions=MAG.EXCLUSIONS,
        cohort=MAG.COHORT,
    log:
        "logs/magnification/measure.log",
    benchmark:
        "benchmarks/magnification/measure.tsv"
    threads: 1
    resources:
        mem_mb=RES.MEM_SMALL_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    params:
        # the folder the sheet's file column is relative to (the demo sheet's own folder)
        images_root=lambda wc, input: MAG.images_root(config, input.sheet, input.images),
        true_diameter_mm=MAG_CFG["true_diameter_mm"],
        spacing_tag=MAG_CFG["spacing_tag"],
        spacing_fallback=MAG_CFG["spacing_fallback"],
        device_correction=MAG_CFG["device_correction"],
        min_points_per_edge=MAG_CFG["min_points_per_edge"],
        max_edge_angle_deg=MAG_CFG["max_edge_angle_deg"],
        main_observer=MAG_CFG["main_observer"],
        readings=MAG_CFG["readings"],
        auto_observer=MAG_CFG["auto_observer"],
        plausibility=MAG.measure_params(config),  # the ranges it checks, keys sorted
    script:
        "../scripts/magnification_measure.py"


rule magnification_icc:
    input:
        per_image=MAG.PER_IMAGE,
    output:
        report(MAG.ICC, caption="../report/magnification_icc.rst", category="5.1 Magnification"),
    log:
        "logs/magnification/icc.log",
    benchmark:
        "benchmarks/magnification/icc.tsv"
    localrule: True
    threads: 1
    resources:
        mem_mb=RES.MEM_MEDIUM_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    params:
        main_observer=MAG_CFG["main_observer"],
        include_main=MAG_CFG["icc_include_main_observer"],
        auto_observer=MAG_CFG["auto_observer"],
    script:
        "../scripts/magnification_icc.py"


rule magnification_agreement_auto:
    input:
        per_image=MAG.PER_IMAGE,
    output:
        report(MAG.AGREEMENT_AUTO, caption="../report/magnification_agreement_auto.rst", category="5.1 Magnification"),
    log:
        "logs/magnification/agreement_auto.log",
    benchmark:
        "benchmarks/magnification/agreement_auto.tsv"
    localrule: True
    threads: 1
    resources:
        mem_mb=RES.MEM_MEDIUM_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    params:
        main_observer=MAG_CFG["main_observer"],
        auto_observer=MAG_CFG["auto_observer"],
        auto_enabled=MAG.autoread_enabled(config),
    script:
        "../scripts/magnification_agreement_auto.py"


rule magnification_statistics:
    input:
        cohort=MAG.COHORT,
    output:
        statistics=report(
            MAG.STATISTICS,
            caption="../report/magnification_statistics.rst",
            category="5.1 Magnification",
        ),
        lines=MAG.FIT_LINES,
    log:
        "logs/magnification/statistics.log",
    benchmark:
        "benchmarks/magnification/statistics.tsv"
    localrule: True
    threads: 1
    resources:
        mem_mb=RES.MEM_MEDIUM_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    params:
        alpha=MAG_CFG["alpha"],
        min_df=MAG_CFG["effect_size_min_df"],
    script:
        "../scripts/magnification_statistics.py"


rule magnification_validation:
    input:
        per_image=MAG.PER_IMAGE,
        autoread=MAG.AUTOREAD,
        truth=data_source.DEMO_MAGNIFICATION_TRUTH,
    output:
        table=report(MAG.VALIDATION, caption="../report/magnification_validation.rst", category="Validation"),
        conditions=report(
            MAG.VALIDATION_CONDITIONS,
            caption="../report/magnification_validation_conditions.rst",
            category="Validation",
        ),
    log:
        "logs/magnification/validation.log",
    benchmark:
        "benchmarks/magnification/validation.tsv"
    localrule: True
    threads: 1
    resources:
        mem_mb=RES.MEM_MEDIUM_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    params:
        auto_observer=MAG_CFG["auto_observer"],
    script:
        "../scripts/magnification_validation.py"


# a study without magnification data (and no data.magnification.demo) leaves the stage out
if data_source.stage_runs(config, "magnification"):
    register(
        outputs=MAG.outputs(config),
        raw=[MAG_IN["sheet"], MAG_IN["images"], MAG_IN["annotations"]],
    )
