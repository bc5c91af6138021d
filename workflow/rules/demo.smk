# Rules generating the synthetic demo cohort (the embedded default when `data` is empty).
# Ground truth goes to its own file, read only by validation rules and the tests.
# Paths: rtsa.source (data_source, common.smk); the generator's own inputs: rtsa.demo.targets.
from rtsa.demo import targets as demo_targets


rule demo_magnification:
    output:
        sheet=data_source.DEMO_MAGNIFICATION_SHEET,
        images=directory(data_source.DEMO_MAGNIFICATION_DICOM),
        annotations=directory(data_source.DEMO_MAGNIFICATION_ANNOTATIONS),
        truth=data_source.DEMO_MAGNIFICATION_TRUTH,
    log:
        "logs/demo/magnification.log",
    benchmark:
        "benchmarks/demo/magnification.tsv"
    localrule: True
    threads: 1
    resources:
        # 98 whole films (2667 x 1945, rendered and encoded): 372 MB, 148 s on two loaded cores
        mem_mb=RES.MEM_MEDIUM_MB,
        runtime=RES.RUNTIME_DEMO_FILMS_MIN,
    params:
        cfg=config["demo"]["magnification"],
        seed=config["demo"]["seed"],
        # the observers' implant-edge clicks are the geometry operators' (one population)
        edge_click_sd_mm=config["demo"]["geometry"]["edge_click_sd_mm"],
    script:
        "../scripts/demo_magnification.py"


rule demo_geometry:
    input:
        bones=lambda wc: demo_targets.geometry_bones(config),  # the OpenSim bones of anatomy: opensim
    output:
        sheet=data_source.DEMO_GEOMETRY_SHEET,
        truth=data_source.DEMO_GEOMETRY_TRUTH,
        shoulders=directory(data_source.DEMO_GEOMETRY_SHOULDERS),
    log:
        "logs/demo/geometry.log",
    benchmark:
        "benchmarks/demo/geometry.tsv"
    threads: 1
    resources:
        mem_mb=RES.MEM_LARGE_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    params:
        cfg=config["demo"]["geometry"],
        seed=config["demo"]["seed"],
        outdir=lambda wc, output: str(Path(output.sheet).parent),
        model_dir=config["data"]["msk"]["model_dir"],
        model_file=config["data"]["msk"]["model_file"],
    script:
        "../scripts/demo_geometry.py"
