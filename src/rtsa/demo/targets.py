"""Where the generated demo cohort is written (workflow/rules/demo.smk) and how a stage tells
whether it reads the demo or configured real data (an empty ``data.<stage>.sheet``)."""

from __future__ import annotations

DEMO = "results/demo"
MAGNIFICATION = f"{DEMO}/magnification"
MAGNIFICATION_SHEET = f"{MAGNIFICATION}/radiographs.tsv"
MAGNIFICATION_DICOM = f"{MAGNIFICATION}/dicom"
MAGNIFICATION_ANNOTATIONS = f"{MAGNIFICATION}/annotations"
MAGNIFICATION_TRUTH = f"{MAGNIFICATION}/ground_truth.tsv"
GEOMETRY = f"{DEMO}/geometry"
GEOMETRY_SHEET = f"{GEOMETRY}/shoulders.tsv"
GEOMETRY_SHOULDERS = f"{GEOMETRY}/shoulders"
GEOMETRY_TRUTH = f"{GEOMETRY}/ground_truth.tsv"


def data_path(config, section: str, key: str) -> str:
    """``config[data][section][key]`` ("" selects the demo)."""
    return config["data"][section][key] or ""


def uses_demo(config, section: str) -> bool:
    """The stage reads the generated demo when its real-data sheet is not configured."""
    return data_path(config, section, "sheet") == ""


def geometry_bones(config) -> list[str]:
    """The OpenSim files the demo's ``opensim`` anatomy reads (none for ``analytic``); a missing
    one is an input error naming the file and the switch (rtsa.demo.anatomy.check_model_files)."""
    if config["demo"]["geometry"]["anatomy"] != "opensim":
        return []
    from rtsa.demo.anatomy import check_model_files

    msk = config["data"]["msk"]
    return [str(f) for f in check_model_files(msk["model_dir"], msk["model_file"]).values()]
