"""File names and targets of the patients stage (workflow/rules/patients.smk): each measured
shoulder's own virtual RTSA, solved at the safe zone's postures (docs/patients.md)."""

from __future__ import annotations

from rtsa import source
from rtsa.cohort import targets as cohort_targets
from rtsa.geometry import targets as geometry
from rtsa.io import BOOL, FLOAT, INT, NUMBER, STR, Table
from rtsa.msk import targets as msk_targets
from rtsa.surgery import targets as surgery
from rtsa.uncertainty import targets as uncertainty

DIR = "results/patients"
# one shoulder's own RTSA state solved at the grid's trials and angles: the surgery stage's grid
# columns with the shoulder in front (no rows when its geometry fit did not converge)
SHOULDER_LOAD = Table(DIR + "/{shoulder}/load.tsv", "angle of a safe-zone trial solved in one mode in one "
                      "shoulder's own RTSA state", {"shoulder_id": STR, **surgery.GRID_TRIAL_LOAD.dtypes})
# the interval of the shoulder's load from its geometry interval (the box's corners), on demand
SHOULDER_INTERVAL = Table(DIR + "/{shoulder}/interval.tsv", "posture and mode of one shoulder: its load's interval "
                          "over the corners of its geometry interval", {
    "shoulder_id": STR, "motion": STR, "angle_deg": NUMBER, "mode": STR, "R_lo_N": FLOAT, "R_hi_N": FLOAT,
    "corners": INT, "interval": STR})
_GEOMETRY = {"cor_medial_mm": FLOAT, "cor_inferior_mm": FLOAT, "prolongation_axial_mm": FLOAT,
             "prolongation_lateral_mm": FLOAT}
LOADS = Table(f"{DIR}/loads.tsv", "shoulder x posture (motion, angle, mode): its own RTSA load against the "
              "anatomical one, inside or outside the safe zone", {
    "shoulder_id": STR, "patient_id": STR, **_GEOMETRY, "motion": STR, "trial": STR, "angle_deg": NUMBER,
    "mode": STR, "x": FLOAT, "R_N": FLOAT, "R_pct_bw": FLOAT, "anatomical_R_N": FLOAT, "ratio": FLOAT,
    "change_pct": FLOAT, "inside": BOOL, "converged": BOOL, "reserve_flag": BOOL, "reserve_fraction": FLOAT,
    "anatomical_reserve_flag": BOOL, "R_lo_N": FLOAT, "R_hi_N": FLOAT, "interval": STR})
EXACT_VS_GRID = Table(f"{DIR}/exact_vs_grid.tsv", "shoulder x posture: the safe-zone grid (cohort-mean COR) "
                      "interpolated at the shoulder's prolongation beside its exact solve (difference in % of the "
                      "anatomical load)", {
    "shoulder_id": STR, **_GEOMETRY, "cor_medial_offset_mm": FLOAT, "cor_inferior_offset_mm": FLOAT,
    "motion": STR, "angle_deg": NUMBER, "mode": STR, "anatomical_R_N": FLOAT, "exact_R_N": FLOAT,
    "grid_R_N": FLOAT, "difference_N": FLOAT, "difference_pct": FLOAT, "in_grid": BOOL, "exact_inside": BOOL,
    "grid_inside": BOOL, "same_side": BOOL})
SUMMARY = Table(f"{DIR}/summary.tsv", "motion, angle and mode: how many shoulders lie outside the safe zone, and "
                "how well the cohort-mean grid predicts their exact load", {
    "motion": STR, "angle_deg": NUMBER, "mode": STR, "n_shoulders": INT, "n_outside": INT,
    "median_ratio": FLOAT, "max_ratio": FLOAT, "n_reserve_flagged": INT, "n_in_grid": INT,
    "median_abs_difference_pct": FLOAT, "max_abs_difference_pct": FLOAT, "n_side_disagree": INT})

# the predicted load change at patients.posture against the geometry and the cohort's variables
# (the cohort stage's statistics and its columns)
STATISTICS = cohort_targets.STATISTICS.at(f"{DIR}/statistics.tsv", "result of the cohort statistics of the "
                                          "predicted load change at the chapter's posture, with its sentence")
SENTENCES = Table(f"{DIR}/sentences.tsv", "sentence of the patients chapter, its numbers from the tables",
                  {"name": STR, "sentence": STR})

# one printable page per shoulder (results/patients/cards/<shoulder>.html), their index, and the
# links the document places in the chapter (reStructuredText, relative to the document's folder)
CARDS_DIR = f"{DIR}/cards"
CARDS = Table(f"{DIR}/cards.tsv", "shoulder's card: its file and at how many postures it lies outside the safe zone",
              {"shoulder_id": STR, "file": STR, "n_outside": INT})
CARD_LINKS = Table(f"{DIR}/card_links.tsv", "the cards' links as the document shows them", {"name": STR, "text": STR})
DOCUMENT_DIR = "results/report"  # the document's folder (rtsa.report.targets.HTML's), the links' base

# what the stage reads of the stages below
SHOULDER_GEOMETRY = geometry.SHOULDER_JSON
UNCERTAINTY_COHORT = uncertainty.COHORT  # the geometry intervals (with the method error)
SHOULDER_COMPLEX = geometry.SHOULDER_FIGURE  # the gallery's <shoulder>.png, drawn by geometry_gallery
GALLERY_INDEX = geometry.FIGURE_INDEX
GEOMETRY_COHORT = geometry.COHORT
GRID_LOAD = surgery.GRID_LOAD
SAFE_ZONE = surgery.SAFE_ZONE
MSK_MUSCLES = msk_targets.TAB09
MSK_SEGMENTS = msk_targets.TAB10


def in_default_run(config) -> bool:
    """The stage is in `all` and the document only with patients.in_document (docs/patients.md: cost)."""
    return bool(config["patients"]["in_document"]) and enabled(config)


def enabled(config) -> bool:
    """The stage runs when the surgery stage does (its grid is the reference and the shortcut) and
    the geometry stage has data (a study without it leaves the stage out: rtsa.source)."""
    return surgery.enabled(config) and source.stage_runs(config, "patients")


def outputs(config) -> list[str]:
    return [LOADS, EXACT_VS_GRID, SUMMARY, STATISTICS, SENTENCES, CARDS, CARD_LINKS]


def all_outputs(config) -> list[str]:
    return outputs(config) if in_default_run(config) else []


def with_intervals(config) -> bool:
    """The load's interval is computed when the uncertainty stage is in the run
    (uncertainty.in_document): its cohort table gives each shoulder's geometry interval."""
    return uncertainty.in_document(config)


def interval_inputs(shoulders: list[str], config) -> list[str]:
    """The per-shoulder interval tables the tables job reads (none without the intervals)."""
    return [SHOULDER_INTERVAL.format(shoulder=s) for s in shoulders] if with_intervals(config) else []


def card_intervals(config) -> list[str]:
    """The geometry intervals the cards show (the uncertainty cohort table), when computed."""
    return [UNCERTAINTY_COHORT] if with_intervals(config) else []


def model_file(config) -> str:
    return msk_targets.model_file(config)


def trials(config) -> list[str]:
    """The safe zone's trials (one per motion), as the grid solves them."""
    return surgery.grid_trials(config)


def trial_files(config) -> list[str]:
    return surgery.grid_trial_files(config)


def shoulder_params(config) -> dict:
    """What one shoulder's job takes of the config: the RTSA edits' muscles and wraps, the grid's
    trials, angles and x axes, the muscle model, the solver (all shoulders alike)."""
    s = config["surgery"]
    return {**surgery.grid_angles(config), **surgery.solver_params(config), "x_axis": surgery.grid_x_axes(config),
            "model": s["model"], "removed_muscles": list(s["removed_muscles"]),
            "cor_carry_wraps": list(s["cor_carry_wraps"]), "motions": config["msk"]["trials"]}


def table_params(config) -> dict:
    """What the tables job takes of the config: the body mass of the %BW, the cohort statistics'
    settings, the chapter's posture."""
    return {"body_mass_kg": config["msk"]["body_mass_kg"], "cohort": config["cohort"],
            "posture": posture(config)}


def posture(config) -> dict:
    """The posture of the chapter's statistics: motion, angle_deg, mode (patients.posture)."""
    p = config["patients"]["posture"]
    return {"motion": p["motion"], "angle_deg": float(p["angle_deg"]), "mode": p["mode"]}


def config_problems(config) -> list[str]:
    """The chapter's posture must be one the safe zone solves (checked at start when the stage runs)."""
    if not enabled(config):
        return []
    p, sz = config["patients"]["posture"], config["surgery"]["safe_zone"]
    out = []
    if p["motion"] not in sz["trials"]:
        out.append(f"config patients.posture.motion: {p['motion']} is not one of surgery.safe_zone.trials")
    if not any(abs(float(a) - float(p["angle_deg"])) < 1e-9 for a in sz["angles_deg"]):
        out.append(f"config patients.posture.angle_deg: {p['angle_deg']} is not one of surgery.safe_zone.angles_deg")
    return out
