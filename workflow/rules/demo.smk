# Rules generating the synthetic demo cohort (the embedded default when `data` is empty).
# Ground truth goes to its own file, read only by validation rules and the tests.


rule demo_magnification:
    output:
        sheet=demo_targets.MAGNIFICATION_SHEET,
        images=directory(demo_targets.MAGNIFICATION_DICOM),
        annotations=directory(demo_targets.MAGNIFICATION_ANNOTATIONS),
        truth=demo_targets.MAGNIFICATION_TRUTH,
    params:
        cfg=config["demo"]["magnification"],
        seed=config["demo"]["seed"],
    localrule: True
    threads: 1
    resources:
        mem_mb=768,
        runtime=2,
    log:
        "logs/demo/magnification.log",
    benchmark:
        "benchmarks/demo/magnification.tsv"
    script:
        "../scripts/demo_magnification.py"


def demo_geometry_bones(wc=None):
    """The OpenSim bones the opensim demo anatomy reads (none for the analytic one); a missing
    file stops the plan with its name and the switch (rtsa.demo.anatomy.check_model_files)."""
    if config["demo"]["geometry"]["anatomy"] != "opensim":
        return []
    from rtsa.demo.anatomy import check_model_files
    from rtsa.errors import InputDataError

    try:
        files = check_model_files(config["data"]["msk"]["model_dir"], config["data"]["msk"]["model_file"])
    except InputDataError as exc:
        raise WorkflowError(f"demo_geometry: {exc}") from None
    return [str(f) for f in files.values()]


rule demo_geometry:
    input:
        bones=demo_geometry_bones,
    output:
        sheet=demo_targets.GEOMETRY_SHEET,
        truth=demo_targets.GEOMETRY_TRUTH,
        shoulders=directory(demo_targets.GEOMETRY_SHOULDERS),
    params:
        cfg=config["demo"]["geometry"],
        seed=config["demo"]["seed"],
        outdir=lambda wc, output: str(Path(output.sheet).parent),
        model_dir=config["data"]["msk"]["model_dir"],
        model_file=config["data"]["msk"]["model_file"],
    threads: 1
    resources:
        mem_mb=1536,
        runtime=2,
    log:
        "logs/demo/geometry.log",
    benchmark:
        "benchmarks/demo/geometry.tsv"
    script:
        "../scripts/demo_geometry.py"
