"""File names and targets of stage 3: virtual surgeries (Tab. 2) and sensitivity analyses
(Tab. 3-7), workflow/rules/verification.smk."""

from __future__ import annotations

from rtsa import source
from rtsa.io import BOOL, BOOL_OR_BLANK, FLOAT, INT, NUMBER, STR, Table
from rtsa.geometry import targets as geometry
from rtsa.verification.centring import COMPONENTS as CENTRING_COMPONENTS
from rtsa.verification.selection import SELECTION_COLUMNS
from rtsa.verification.sensitivity import ANALYSES, LONG_COLUMNS

VERIFICATION = "results/verification"
SENSITIVITY = "results/sensitivity"
_SELECTION = {c: INT if c.startswith("draw_") else STR for c in SELECTION_COLUMNS}
VER_SELECTION = Table(f"{VERIFICATION}/selection.tsv", "shoulder drawn for the virtual surgeries, its label (A, B, "
                      "...) and the draw", _SELECTION)
VER_SHOULDER = VERIFICATION + "/shoulders/{shoulder}.json"
# Tab. 2: a row per drawn shoulder (values blank where its fit did not converge; *_raw: as
# measured), then the mean and SD rows (n: how many entered; converged blank)
VIRTUAL_SURGERY = Table(f"{VERIFICATION}/virtual_surgery.tsv", "virtual surgery of a drawn shoulder (Tab. 2), or "
                        "their mean or SD", {
    "row": STR, "label": STR, "shoulder_id": STR, "patient_id": STR, "inferior_shift_mm": FLOAT,
    "medial_shift_mm": FLOAT, "d_T_mm": FLOAT, "n": NUMBER, "converged": BOOL_OR_BLANK, "flag": STR,
    "prolongation_axial_mm": FLOAT, "prolongation_lateral_mm": FLOAT, "magnification_preop_pct": FLOAT,
    "magnification_postop_pct": FLOAT, "iou_preop": FLOAT, "iou_postop": FLOAT, "iou_clavicle": FLOAT,
    "view_preop_deg": FLOAT, "view_postop_deg": FLOAT, "inferior_shift_mm_raw": FLOAT,
    "medial_shift_mm_raw": FLOAT, "d_T_mm_raw": FLOAT, "expected_d_T_mm": NUMBER})
SENS_SELECTION = VER_SELECTION.at(f"{SENSITIVITY}/selection.tsv", "shoulder drawn for the sensitivity analyses, its "
                                  "label (A, B, ...) and the draw")
# a sensitivity analysis's cells: one row per setting value (row grid), the default fit (row
# default) and the optimised setting (row optimised) of a drawn shoulder; the value and the
# setting_value are the grid's (whole numbers or not), the flag why a fit did not converge
_LONG = {"analysis": STR, "label": STR, "shoulder_id": STR, "patient_id": STR, "row": STR, "value": NUMBER,
         "setting": STR, "setting_value": NUMBER, "is_default": BOOL, "converged": BOOL, "flag": STR,
         "n_views": INT, "n_nodes": INT, "reused": BOOL}
SENS_CELLS = Table(SENSITIVITY + "/cells/{analysis}/{shoulder}.tsv", "setting of one sensitivity analysis on one "
                   "drawn shoulder and its fit", {c: _LONG.get(c, FLOAT) for c in LONG_COLUMNS})
SENS_LONG = SENS_CELLS.at(SENSITIVITY + "/{analysis}.tsv", "setting of one sensitivity analysis on a drawn shoulder "
                          "and its fit, every drawn shoulder")
# Tab. 3-7 as printed: d_T per setting value and patient ("-": no convergence, "*": the default)
SENS_TABLE = Table(SENSITIVITY + "/{analysis}_table.tsv", "setting value of a sensitivity analysis (Tab. 3-7): d_T "
                   "per drawn patient as printed", {"row": STR, "value": NUMBER, "setting": STR,
                                                    "Patient {label}": STR})
CACHE_CHECK = Table(f"{SENSITIVITY}/cache_check.tsv", "analysis of the first drawn shoulder re-run without the caches: "
                    "whether its cells are the same", {
    "analysis": STR, "shoulder_id": STR, "rows": INT, "identical": BOOL, "max_abs_diff_d_T_mm": FLOAT,
    "seconds_uncached": FLOAT, "seconds_cached": FLOAT})
# beyond the thesis, demo only (reads the ground truth): the films' centring difference (rtsa.verification.centring)
# a row per film version (orthographic reference, each centring difference) and correction
# (parallax none, corrected, true_depth); the correction's depth and factors on its rows only
_CENTRING = {"shoulder_id": STR, "projection": STR, "parallax": STR, "centring_mm": NUMBER, "converged": BOOL,
             "flag": STR, **{f"{c}_{what}": FLOAT for c in CENTRING_COMPONENTS for what in ("measured", "true", "error")},
             "clavicle_depth_mm": NUMBER, "clavicle_true_depth_mm": FLOAT, "factor_preop": FLOAT, "factor_postop": FLOAT,
             "factor_residual_max": FLOAT}
_CORRECTION = ("clavicle_depth_mm", "clavicle_true_depth_mm", "factor_preop", "factor_postop", "factor_residual_max")
CENTRING_SHOULDER = Table(SENSITIVITY + "/centring/{shoulder}.tsv", "film version and parallax correction of one drawn "
                          "demo shoulder: its outputs against the version's ground truth", _CENTRING, optional=_CORRECTION)
CENTRING_LONG = CENTRING_SHOULDER.at(f"{SENSITIVITY}/centring.tsv", "film version and parallax correction of a drawn demo "
                                     "shoulder: its outputs against the version's ground truth, every drawn shoulder")
CENTRING_TABLE = Table(f"{SENSITIVITY}/centring_table.tsv", "film version and correction: the mean error and mean "
                       "absolute error of each component over the converged shoulders", {
    "projection": STR, "parallax": STR, "centring_mm": NUMBER, "n_shoulders": INT, "n_converged": INT,
    **{f"{c}_{what}": FLOAT for c in CENTRING_COMPONENTS for what in ("mean_error", "mean_abs_error")}})


def virtual_cut(config) -> dict:
    """The virtual surgery's cut, config verification's keys of it (a parameter of every shoulder job)."""
    from rtsa.verification.virtual_surgery import cut_config

    return cut_config(config["verification"])


def analyses(config) -> list[str]:
    """The analyses of Tab. 3-7 this configuration runs, in the thesis's order."""
    chosen = set(config["sensitivity"]["analyses"])
    return [a for a in ANALYSES if a in chosen]


def centring_outputs(config) -> list[str]:
    """The tables of the on-demand target ``centring`` (none unless the geometry stage reads the demo)."""
    return [CENTRING_LONG, CENTRING_TABLE] if source.uses_demo(config, "geometry") else []


def centring_in_document(config) -> bool:
    """The centring analysis is in `all` and the document only with sensitivity.centring_in_document (on the demo)."""
    return bool(config["sensitivity"]["centring_in_document"]) and bool(centring_outputs(config))


def outputs(config) -> list[str]:
    return [VIRTUAL_SURGERY] + [p.format(analysis=a) for a in analyses(config) for p in (SENS_LONG, SENS_TABLE)]


# --------------------------------------------------------------------------- what the rules read
# The geometry stage's files that this stage's jobs read (workflow/rules/verification.smk reads
# its own stage's targets): the checked sheet (the draws' population and the shoulders' files) and
# a shoulder's default measurement (the sensitivity cells vary one setting from it).
GEOMETRY_SHEET = geometry.SHEET
GEOMETRY_SHOULDER = geometry.SHOULDER_JSON
#: the analyses of the on-demand cache check (sensitivity_cache_check): the first drawn shoulder's
#: cells re-run without the scan cache and the shared contour fits (rotation: the analysis whose
#: cells share the most fits)
CACHE_CHECK_ANALYSES = ["rotation", "ratio", "nodes"]


def cells_grids(config, analyses) -> dict[str, list]:
    """The grid of values of each of ``analyses`` (a sensitivity cells job's parameter)."""
    return {a: config["sensitivity"]["grids"][a] for a in analyses}


def on_demand_analyses(config) -> list[str]:
    """The analyses with a grid that ``all`` does not build (e.g. ``resection``): asked for by
    their table, one job per shoulder each."""
    chosen = analyses(config)
    return [a for a in ANALYSES if a not in chosen and a in config["sensitivity"]["grids"]]


def all_outputs(config) -> list[str]:
    """What `all` builds of this stage: :func:`outputs`, and the centring analysis's tables with
    sensitivity.centring_in_document (on the demo)."""
    return outputs(config) + (centring_outputs(config) if centring_in_document(config) else [])


def config_problems(config) -> list[str]:
    """The seeded draws against the configured geometry sheet, at start (rtsa.configcheck): a draw
    larger than the sheet's included shoulders (rows not marked ``exclude``) names its config key.
    The demo's sheet is written by the run, and an unreadable sheet is the geometry stage's error."""
    if source.uses_demo(config, "geometry") or not source.section_runs(config, "geometry"):
        return []
    from pathlib import Path

    from rtsa.geometry import read_shoulder_sheet

    sheet = source.data_path(config, "geometry", "sheet")
    if not Path(sheet).is_file():
        return []
    try:
        df = read_shoulder_sheet(sheet)
    except Exception:  # noqa: BLE001 - the geometry stage reports a bad sheet with its own message
        return []
    included = int((~df["excluded"].astype(bool)).sum()) if "excluded" in df else len(df)
    draws = [("verification.n_shoulders", config["verification"]["n_shoulders"])]
    if analyses(config):
        draws.append(("sensitivity.n_shoulders", config["sensitivity"]["n_shoulders"]))
    return [f"config {key} = {n}: the geometry sheet {sheet} has {included} included shoulder(s); the draw "
            f"needs at most that many (set {key}: {included} or fewer)" for key, n in draws if n > included]
