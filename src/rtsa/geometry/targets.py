"""File names and targets of the per-shoulder geometry stage (workflow/rules/geometry.smk)."""

from __future__ import annotations

import csv
import functools
import os
from pathlib import Path

from rtsa import source
from rtsa.geometry.columns import COHORT_COLUMNS, OUTPUT_COLUMNS, SHEET_COLUMNS
from rtsa.io import BOOL, FLOAT, INT, NUMBER, STR, Table
from rtsa.geometry.run import GeometryRun, run_of_config
from rtsa.magnification import targets as magnification

DIR = "results/geometry"
_OUTPUTS = {c: FLOAT for c in OUTPUT_COLUMNS}
_COVARIATES = {"shoulder_id": STR, "patient_id": STR, "side": STR, "sex": STR, "age_years": NUMBER,
               "height_cm": NUMBER, "weight_kg": NUMBER, "bmi_kg_m2": FLOAT, "indication": STR, "surgeon": STR,
               "glenosphere": STR}
# the checked sheet (checkpoint), file columns relative to the working directory; the study's
# sheet's columns in its order, its further columns kept as text
SHEET = Table(f"{DIR}/shoulders.tsv", "shoulder of the study's sheet, checked (files found, excluded or not, why)", {
    **{c: _COVARIATES.get(c, STR) for c in SHEET_COLUMNS}, "bmi_kg_m2": FLOAT, "exclude": STR,
    "exclusion_reason": STR, "segmentation_unit": STR, "ct_series": STR, "excluded": BOOL, "{column}": STR},
    optional=("ct_series",), ordered=False)
SHOULDER_JSON = DIR + "/{shoulder}/geometry.json"
SHOULDER_STL = DIR + "/{shoulder}/humerus.stl"
# the per-shoulder gallery: one job draws every included shoulder into this folder, one file per
# shoulder and format (<shoulder>.pdf, <shoulder>.png); FIGURE_INDEX lists them
GALLERY = f"{DIR}/shoulder_complex"
SHOULDER_FIGURE = GALLERY + "/{shoulder}"
COHORT = Table(f"{DIR}/cohort.tsv", "shoulder of the cohort: covariates, geometry change, fit quality (contract in "
               "docs/cohort.md)", {c: _COVARIATES.get(c, FLOAT) for c in COHORT_COLUMNS})
EXCLUSIONS = Table(f"{DIR}/exclusions.tsv", "shoulder left out of the cohort, at which stage, why", {
    "shoulder_id": STR, "patient_id": STR, "stage": STR, "reason": STR})
VALIDATION = Table(f"{DIR}/validation.tsv", "demo only: a shoulder's outputs measured against the true ones, or a "
                   "summary of the errors (shoulder_id summary_<statistic>)", {
    "shoulder_id": STR, **{f"{c}_{what}": FLOAT for c in OUTPUT_COLUMNS for what in ("measured", "true", "error")}})
VALIDATION_CONDITIONS = Table(f"{DIR}/validation_conditions.tsv", "demo only: the errors of the shoulders of one group of "
                              "one condition (cut level, tuberosity gap, head shape; condition all: every shoulder)", {
    "condition": STR, "group": STR, "n": INT,
    **{f"{c}_{what}": FLOAT for c in ("cor_medial_mm", "cor_inferior_mm", "prolongation_axial_mm",
                                      "prolongation_lateral_mm") for what in ("bias", "mae", "max_abs")}})
SEARCH_CHECK = Table(f"{DIR}/search_check.tsv", "search (pruned, exhaustive) of the first included shoulder: the fits "
                     "chosen, the outputs, the CPU time", {
    "shoulder_id": STR, "search": STR, "cpu_s": FLOAT,
    **{f"{w}_{k}": d for w in ("preop", "postop")
       for k, d in (("view_angle_deg", NUMBER), ("magnification_pct", FLOAT), ("iou", FLOAT), ("n_fits", INT))},
    **_OUTPUTS})
FIGURE_INDEX = Table(f"{DIR}/shoulder_complex_figures.tsv", "file of the shoulder gallery (one per shoulder and format)",
                     {"shoulder_id": STR, "file": STR})
FILE_COLUMNS = ("ct", "preop_radiograph", "postop_radiograph", "preop_segmentation", "postop_segmentation")
ROW_COLUMNS = ("shoulder_id", "patient_id", "side", "glenosphere", "segmentation_unit")  # segmentation_unit: optional


def sheet_input(config) -> str:
    """The shoulder sheet the stage starts from: the demo's, or data.geometry.sheet."""
    if source.uses_demo(config, "geometry"):
        return source.DEMO_GEOMETRY_SHEET
    sheet = source.data_path(config, "geometry", "sheet")
    if not Path(sheet).is_file():
        raise FileNotFoundError(f"config data.geometry.sheet: {sheet} does not exist")
    return sheet


def sheet_root(config, sheet: str) -> str:
    """Folder the sheet's file columns are relative to: data.geometry.root, else the sheet's folder."""
    if source.uses_demo(config, "geometry"):
        return str(Path(sheet).parent)
    return source.data_path(config, "geometry", "root") or str(Path(sheet).parent)


def sheet_params(config) -> dict:
    """The plausibility ranges the sheet's check uses (height, weight, age), keys sorted."""
    from rtsa.plausibility import COVARIATES

    return source.canonical({key: config["plausibility"][key] for key, _, _ in COVARIATES.values()})


def geometry_run(config) -> GeometryRun:
    """How every job that runs the geometry method (stages 2 and 3, the uncertainty refits) runs
    it (rtsa.geometry.run): the settings, the CT bone threshold, the radiograph reader's
    pixel-spacing arguments and, when geometry.magnification_range_pct is empty, the magnification
    study's statistics table (its observed range), then an input of every such job."""
    return run_of_config(config, magnification.STATISTICS)


def outputs(config) -> list[str]:
    out = [COHORT, EXCLUSIONS, FIGURE_INDEX, SEARCH_CHECK]
    return out + ([VALIDATION, VALIDATION_CONDITIONS] if source.uses_demo(config, "geometry") else [])


def sheet_rows(path) -> dict[str, dict[str, str]]:
    """shoulder_id -> row (text values, file order) of the checked geometry sheet. Read once per
    version of the file: the rules' input, parameter and resource functions ask for it per job.
    The rows are shared: read them, don't change them."""
    st = os.stat(path)
    return _sheet_rows(str(path), st.st_mtime_ns, st.st_size)


@functools.lru_cache(maxsize=8)
def _sheet_rows(path: str, mtime_ns: int, size: int) -> dict[str, dict[str, str]]:
    with open(path, newline="") as fh:
        return {r["shoulder_id"]: r for r in csv.DictReader(fh, delimiter="\t")}


# --------------------------------------------------------------------------- what the rules declare
def raw_inputs(config) -> list[str]:
    """The raw inputs whose checksums the document records: the folder of the shoulder sheet."""
    return [str(Path(sheet_input(config)).parent)]


def gallery_patterns(config) -> list[str]:
    """The gallery's files in `snakemake --report`: one per shoulder and format (config figures.formats)."""
    return [f"{{shoulder}}.{fmt}" for fmt in config["figures"]["formats"]]


def config_problems(config) -> list[str]:
    """A study's geometry stage without its magnification stage needs its own scan range
    (geometry.magnification_range_pct): the empty default takes the magnification study's observed
    range, which such a study does not have (and the demo's is not the study's)."""
    if (source.section_runs(config, "geometry") and not source.section_runs(config, "magnification")
            and not config["geometry"]["magnification_range_pct"]):
        return ["config geometry.magnification_range_pct = []: the observed range of the magnification stage, "
                "which this study does not run (no data.magnification.sheet): set the scan range, e.g. [5.0, 21.0]"]
    return []
