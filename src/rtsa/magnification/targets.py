"""File names and targets of the magnification stage (workflow/rules/magnification.smk)."""

from __future__ import annotations

from pathlib import Path

from rtsa import source
from rtsa.io import BOOL, FLOAT, INT, NUMBER, STR, Table

DIR = "results/magnification"
# the statistics' and agreement tables' rows: one test, estimate or description each, the
# columns that do not apply to it blank
_STATISTICS = {"name": STR, "groups": STR, "n": NUMBER, "statistic": FLOAT, "df1": FLOAT, "df2": FLOAT, "p": FLOAT,
               "estimate": FLOAT, "sd": FLOAT, "min": FLOAT, "max": FLOAT, "se": FLOAT, "ci_low": FLOAT,
               "ci_high": FLOAT, "sentence": STR}
_FIT_LINES = {"predictor": STR, "x": FLOAT, "fit": FLOAT, "ci_low": FLOAT, "ci_high": FLOAT}

PER_IMAGE = Table(f"{DIR}/per_image.tsv", "reading of one radiograph by one observer (an automatic reading among them)", {
    "image_id": STR, "patient_id": STR, "observer": STR, "diameter_mm": FLOAT, "magnification_pct": FLOAT,
    "edge_angle_deg": FLOAT, "spacing_mm": FLOAT, "spacing_source": STR})
EXCLUSIONS = Table(f"{DIR}/exclusions.tsv", "radiograph, or one observer's reading of it, left out, with the reason "
                   "(observer blank: the whole radiograph)", {"image_id": STR, "observer": STR, "reason": STR})
COHORT = Table(f"{DIR}/cohort.tsv", "radiograph of the cohort analysis: the main observer's reading and the patient", {
    "image_id": STR, "patient_id": STR, "sex": STR, "age": NUMBER, "height_cm": NUMBER, "weight_kg": NUMBER,
    "diameter_mm": FLOAT, "magnification_pct": FLOAT})
ICC = Table(f"{DIR}/icc.tsv", "inter-observer agreement statistic (ICC(2,1)) with its sentence", {
    "name": STR, "icc": FLOAT, "ci_low": FLOAT, "ci_high": FLOAT, "F": FLOAT, "df1": NUMBER, "df2": NUMBER, "p": FLOAT,
    "n_targets": INT, "n_raters": INT, "raters": STR, "main_observer_included": BOOL, "sentence": STR})
STATISTICS = Table(f"{DIR}/statistics.tsv", "descriptive statistic or test of the magnification (Shapiro-Wilk, "
                   "Welch t, regressions, Pearson) with its sentence", _STATISTICS)
FIT_LINES = Table(f"{DIR}/fit_lines.tsv", "point of a fitted regression line and its confidence band (Fig. 72)",
                  _FIT_LINES)
VALIDATION = Table(f"{DIR}/validation.tsv", "demo only: one reading against the true magnification (row image), or an "
                   "observer's summary (row summary)", {
    "row": STR, "image_id": STR, "observer": STR, "magnification_pct": FLOAT, "true_magnification_pct": FLOAT,
    "error_pct": FLOAT, "n": NUMBER, "mean_error_pct": FLOAT, "sd_error_pct": FLOAT, "mae_pct": FLOAT,
    "max_abs_error_pct": FLOAT})
VALIDATION_CONDITIONS = Table(f"{DIR}/validation_conditions.tsv", "demo only: the automatic reading at one level of one "
                              "imaging condition (or all films, or one kind of film unreadable on purpose)", {
    "condition": STR, "level": STR, "n_films": INT, "n_readable": INT, "n_read": INT, "read_fraction": FLOAT,
    "mean_error_pct": FLOAT, "mae_pct": FLOAT, "max_abs_error_pct": FLOAT, "n_unreadable": INT,
    "n_unreadable_refused": INT, "n_refused_without_reason": INT})
# the detector's result per image (read or refused, why)
AUTOREAD = Table(f"{DIR}/autoread.tsv", "radiograph the automatic edge reader read or refused (why)", {
    "image_id": STR, "status": STR, "confidence": FLOAT, "diameter_px": FLOAT, "edge_angle_deg": FLOAT, "rms_px": FLOAT,
    "stretch_mm": FLOAT, "inlier_fraction": FLOAT, "contrast": FLOAT, "edge_blur_mm": FLOAT, "n_lateral": INT,
    "n_medial": INT, "n_candidates": INT, "candidate": INT, "profile_model": BOOL, "seconds": FLOAT, "reason": STR})
AUTO_ANNOTATIONS = f"{DIR}/auto_annotations"  # <image_id>/<auto_observer>.csv of the images read
# ICC and Bland-Altman of the automatic reading
AGREEMENT_AUTO = Table(f"{DIR}/agreement_auto.tsv", "agreement of the automatic reading with the observers (ICC or "
                       "Bland-Altman) with its sentence", {
    "name": STR, "raters": STR, "n_targets": NUMBER, "n_raters": NUMBER, "icc": FLOAT, "ci_low": FLOAT,
    "ci_high": FLOAT, "bias": FLOAT, "sd": FLOAT, "loa_low": FLOAT, "loa_high": FLOAT, "sentence": STR})

def inputs(config) -> dict[str, str]:
    """Sheet, image folder and annotation folder of the study. Raises FileNotFoundError naming a
    configured path that is missing."""
    if source.uses_demo(config, "magnification"):
        return {"sheet": source.DEMO_MAGNIFICATION_SHEET, "images": source.DEMO_MAGNIFICATION_DICOM,
                "annotations": source.DEMO_MAGNIFICATION_ANNOTATIONS}
    sheet = Path(source.data_path(config, "magnification", "sheet"))
    images = source.data_path(config, "magnification", "images_dir") or str(sheet.parent)
    annotations = source.data_path(config, "magnification", "annotations_dir") or str(sheet.parent / "annotations")
    for what, path in (("sheet", sheet), ("images_dir", images), ("annotations_dir", annotations)):
        if not Path(path).exists():
            raise FileNotFoundError(f"config data.magnification.{what}: {path} does not exist")
    return {"sheet": str(sheet), "images": images, "annotations": annotations}


def images_root(config, sheet: str, images: str) -> str:
    """The folder the sheet's ``file`` column is relative to: the demo sheet's own folder, or the
    configured image folder."""
    return str(Path(sheet).parent) if source.uses_demo(config, "magnification") else images


def autoread_params(config) -> dict:
    """What the automatic reader's job uses of config ``magnification``, and nothing else: its
    ``autoread`` settings, the implant's true diameter and the edges' angle limit (its
    :class:`rtsa.magnification.AutoreadSettings`), the observer name it writes, and the pixel-spacing
    reading. A change of any other setting (the ICC's, the statistics') does not re-run it."""
    m = config["magnification"]
    keys = ("autoread", "true_diameter_mm", "max_edge_angle_deg", "auto_observer", "spacing_tag",
            "spacing_fallback", "device_correction")
    return source.canonical({k: m[k] for k in keys})


def measure_params(config) -> dict:
    """The plausibility ranges the measurement uses (a reading's magnification, the sheet's covariates),
    keys sorted: another range (the kinematics', the data check's) does not re-run it."""
    from rtsa.plausibility import COVARIATES

    keys = {"magnification_pct", *(key for key, _, _ in COVARIATES.values())}
    return source.canonical({k: config["plausibility"][k] for k in keys})


def autoread_enabled(config) -> bool:
    """The automatic edge reader runs (magnification.autoread.enabled)."""
    return bool(config["magnification"]["autoread"]["enabled"])


def auto_inputs(config) -> dict[str, str]:
    """The measure rule's automatic annotations: none while the reader is switched off."""
    return {"auto_annotations": AUTO_ANNOTATIONS} if autoread_enabled(config) else {}


def config_problems(config) -> list[str]:
    """Settings of the stage that cannot work together (rtsa.configcheck)."""
    m = config["magnification"]
    if not autoread_enabled(config) and m["readings"] != "manual":
        return [f"config magnification.readings = {m['readings']!r} needs the automatic reader, but "
                f"magnification.autoread.enabled is false (set readings: manual, or enabled: true)"]
    return []


def outputs(config) -> list[str]:
    """The stage's tables in `all` (the validation against the ground truth on the demo only; the
    automatic reader's table only while it runs)."""
    out = [PER_IMAGE, COHORT, EXCLUSIONS, ICC, STATISTICS] + ([AUTOREAD] if autoread_enabled(config) else []) \
        + [AGREEMENT_AUTO]
    return out + ([VALIDATION, VALIDATION_CONDITIONS] if source.uses_demo(config, "magnification") else [])
