"""File names and targets of the virtual-RTSA stage, from the config (used by
workflow/rules/surgery.smk, so that the rule file holds rules only; it reads the msk stage's
files and settings through the functions at the end of this module)."""

from __future__ import annotations

from pathlib import Path

from rtsa import source
from rtsa.io import BOOL, BOOL_OR_BLANK, FLOAT, INT, NUMBER, STR, Table
from rtsa.cohort import targets as cohort_targets
from rtsa.msk import ABDUCTION, ACTIVE, MODES
from rtsa.msk import targets as msk_targets
from rtsa.surgery.states import STATE_COLUMNS, fmt, grid_spec, grid_state


SURGERY = "results/surgery"
# the four numbers of a state [mm]: whole on the safe-zone grid, the cohort's means otherwise
_PARAMETERS = {"cor_medial_mm": NUMBER, "cor_inferior_mm": NUMBER, "prolongation_axial_mm": NUMBER,
               "prolongation_lateral_mm": NUMBER}
STATES = Table(f"{SURGERY}/states.tsv", "model state: its parameters, their source and its model edits (JSON)",
               {c: _PARAMETERS.get(c, STR) for c in STATE_COLUMNS})
GEOMETRY = SURGERY + "/geometry/{state}/{trial}.parquet"
LOAD = msk_targets.LOAD.at(SURGERY + "/load/{state}/{model}/{trial}_{mode}.tsv",
                           "frame of a trial solved with one muscle model and mode in a state of the virtual RTSA")
GRID = f"{SURGERY}/grid/geometry"
GRID_ROW = GRID + "/p{prol}/l{lat}/{trial}.parquet"
GRID_REFERENCE = GRID + "/reference/{trial}.parquet"
GRID_TRIAL_LOAD = Table(SURGERY + "/grid/load_{gtrial}.tsv", "safe-zone grid state (or the anatomical reference) at "
                        "one angle of one trial, solved in one mode", {
    "state": STR, "kind": STR, "prolongation_axial_mm": NUMBER, "prolongation_lateral_mm": NUMBER,
    "cor_medial_mm": NUMBER, "cor_inferior_mm": NUMBER, "parameter_source": STR, "trial": STR, "motion": STR, "model": STR,
    "mode": STR, "angle_deg": NUMBER, "x": NUMBER, "R_N": FLOAT, "Rx_N": FLOAT, "Ry_N": FLOAT, "Rz_N": FLOAT,
    "converged": BOOL, "residual_Nm": FLOAT, "reserve_norm_Nm": FLOAT, "reserve_fraction": FLOAT,
    "reserve_flag": BOOL})
GRID_LOAD = GRID_TRIAL_LOAD.at(f"{SURGERY}/grid_load.tsv", "safe-zone grid state (or the anatomical reference) at one "
                               "angle of one of the grid's trials, solved in one mode")
SAFE_ZONE = Table(f"{SURGERY}/safe_zone.tsv", "motion, angle and mode: the anatomical load and the largest humerus "
                  "prolongation below it", {
    "motion": STR, "angle_deg": NUMBER, "mode": STR, "x_used": NUMBER, "anatomical_R_N": FLOAT,
    "min_grid_R_N": FLOAT, "max_grid_R_N": FLOAT, "largest_prolongation_lat0_mm": NUMBER, "note_lat0": STR,
    "best_lateral_mm": NUMBER, "largest_prolongation_best_mm": NUMBER, "note_best": STR, "safe_fraction": FLOAT,
    "not_converged": INT, "reserve_flagged": INT, "cor_medial_mm": NUMBER, "cor_inferior_mm": NUMBER,
    "parameter_source": STR})
# before (anatomical) and after (the state) per frame, merged on the grid value x: a frame one
# side lacks is blank on that side
_SIDES = {f"{c}_{side}": d for side in ("before", "after")
          for c, d in (("shoulder_elv_deg", NUMBER), ("arm_elevation_deg", NUMBER), ("cor_displacement_mm", FLOAT),
                       ("R_N", FLOAT), ("Rx_N", FLOAT), ("Ry_N", FLOAT), ("Rz_N", FLOAT),
                       ("converged", BOOL_OR_BLANK), ("reserve_flag", BOOL_OR_BLANK))}
COMPARISON = Table(SURGERY + "/comparison_{state}.tsv", "frame of a comparison trial and mode: the joint load before "
                   "(anatomical) and after (the state)", {
    "motion": STR, "trial": STR, "mode": STR, "state": STR, "x": NUMBER, **_SIDES,
    **{f"{c}_change": FLOAT for c in ("R_N", "Rx_N", "Ry_N", "Rz_N")}, "R_ratio": FLOAT})
COMPARISON_SUMMARY = Table(f"{SURGERY}/comparison_summary.tsv", "state, motion and mode at the peak, the mean or an "
                           "angle: the load before and after", {
    "state": STR, "motion": STR, "trial": STR, "mode": STR, "at": STR, "x": NUMBER, "R_before_N": FLOAT,
    "R_after_N": FLOAT, "change_N": FLOAT, "change_pct": FLOAT})
PUBLISHED = msk_targets.PUBLISHED.at(f"{SURGERY}/published_comparison.tsv", "published finding of the virtual-RTSA "
                                     "chapter beside its regenerated value (the files and columns it read)")


def comparison(state: str) -> str:
    """Before/after table of one state (no_rc, rtsa)."""
    return COMPARISON.format(state=state)


def msk_models(config) -> list[str]:
    """The muscle models whose anatomical load tables (the msk stage's, ``msk_targets.LOAD``) this
    stage reads: surgery.model, the "before" of every comparison (passed to
    ``rtsa.msk.targets.load_models``)."""
    return [config["surgery"]["model"]]


def msk_variant_pair(config) -> dict:
    """The RTSA state and flexion trial whose change the msk stage's variants solve again
    (``rtsa.msk.variants``; passed to its rule by workflow/rules/common.smk): the comparison trial
    of flexion, this stage's export of it. Empty when the stage does not run."""
    if not enabled(config):
        return {}
    trial = config["surgery"]["comparison_trials"]["flexion"]
    return {"state": "rtsa", "trial": trial, "geometry": GEOMETRY.format(state="rtsa", trial=trial)}


def outputs(config) -> list[str]:
    return [STATES, GRID_LOAD, SAFE_ZONE, comparison("no_rc"), comparison("rtsa"), COMPARISON_SUMMARY, PUBLISHED]


def published_inputs(config) -> dict[str, str]:
    """The files the published-findings rows of the RTSA chapter read (rtsa.msk.published)."""
    s = config["surgery"]
    trial = s["comparison_trials"][ABDUCTION]
    return {"summary": COMPARISON_SUMMARY, "comparison_rtsa": comparison("rtsa"), "safe_zone": SAFE_ZONE,
            "grid": GRID_LOAD, "before": load_table("anatomical", trial, ACTIVE, s["model"]),
            "after": load_table("rtsa", trial, ACTIVE, s["model"])}


def statistics_input(config) -> list[str]:
    """The cohort statistics the RTSA state's numbers come from, as an input of the states rule:
    none for source 'fixed'; for 'auto' the file when the cohort stage makes it (its
    statistics table) or it exists."""
    par = config["surgery"]["parameters"]
    if par["source"] == "fixed":
        return []
    path = par["statistics"]
    cohort_runs = source.stage_runs(config, "cohort")  # a study without geometry data: no cohort stage
    if par["source"] == "cohort" or (path == cohort_targets.STATISTICS and cohort_runs) or Path(path).exists():
        return [path]
    return []


def load_table(state: str, trial: str, mode: str, model: str) -> str:
    """Load table of a state: the msk stage's for 'anatomical', this stage's otherwise."""
    if state == "anatomical":
        return msk_targets.LOAD.format(state=state, model=model, trial=trial, mode=mode)
    return LOAD.format(state=state, model=model, trial=trial, mode=mode)


def comparison_loads(config: dict, state: str) -> list[str]:
    s = config["surgery"]
    return [load_table(state, t, m, s["model"]) for t in s["comparison_trials"].values() for m in MODES]


def full_states(config: dict) -> dict[str, list[str]]:
    """Full-trial states -> their trials (grid states are exported at the angles only)."""
    comp = config["surgery"]["comparison_trials"]
    return {"no_rc": list(comp.values()), "rtsa": list(comp.values()),
            "fig107_a": [comp[ABDUCTION]], "fig107_b": [comp[ABDUCTION]]}


def full_jobs(config: dict) -> list[tuple[str, str]]:
    """(state, trial) of every full-trial export, in the order the one geometry job and the one
    load job of these states run them."""
    return [(s, t) for s, trials in full_states(config).items() for t in trials]


def state_config(config: dict) -> dict:
    """The part of the surgery config that defines the states (what states.tsv depends on)."""
    s = config["surgery"]
    return {"parameters": s["parameters"], "removed_muscles": s["removed_muscles"],
            "cor_carry_wraps": s["cor_carry_wraps"], "fig107": s["fig107"],
            "safe_zone": {k: s["safe_zone"][k] for k in ("prolongation_mm", "lateral_mm")}}


def grid_geometry_parts(config: dict, n: int) -> list[list[tuple[str, str, str]]]:
    """The grid's geometry exports as at most ``n`` jobs: each a list of (state, trial, output
    file). The rows (one prolongation, every lateralisation and trial) are dealt out in order, in
    contiguous blocks whose sizes differ by at most one, larger blocks first; the anatomical
    reference (the safe-zone boundary) goes with the last block."""
    prol, lat = grid_spec(config["surgery"])
    trials = list(config["surgery"]["safe_zone"]["trials"].values())
    rows = [fmt(p) for p in prol]
    k = max(1, min(n, len(rows)))
    size, extra = divmod(len(rows), k)
    parts, start = [], 0
    for i in range(k):
        stop = start + size + (1 if i < extra else 0)
        part = [(grid_state(float(p), lt), t, GRID_ROW.format(prol=p, lat=fmt(lt), trial=t))
                for p in rows[start:stop] for lt in lat for t in trials]
        parts.append(part)
        start = stop
    parts[-1] += [("grid_reference", t, GRID_REFERENCE.format(trial=t)) for t in trials]
    return parts


def config_problems(config: dict) -> list[str]:
    """Inconsistencies between the surgery and msk sections, as messages (empty = fine); checked
    at start (rtsa.configcheck) when the stage runs (a model is configured: it runs on the msk
    stage's)."""
    if not enabled(config):
        return []
    s, trials = config["surgery"], config["msk"]["trials"]
    out = []
    for where, mapping in (("comparison_trials", s["comparison_trials"]), ("safe_zone.trials", s["safe_zone"]["trials"])):
        for motion, t in mapping.items():
            if t not in trials:
                out.append(f"config surgery.{where}.{motion}: {t} is not one of msk.trials")
            elif trials[t] != motion:
                out.append(f"config surgery.{where}.{motion}: {t} is a {trials[t]} trial")
    missing = [m for m in s["removed_muscles"] if not m]
    if missing:
        out.append("config surgery.removed_muscles: empty name")
    try:
        grid_spec(s)
    except ValueError as exc:
        out.append(str(exc))
    return out


# --------------------------------------------------------------------------- what the rules read and write
# The model, trials, tables and solver of the msk stage that this stage's jobs run on, and the
# files of its jobs, for workflow/rules/surgery.smk (a rule file reads its own stage's targets).
#: the msk stage's Tab. 9 and Tab. 10, as the solver uses them
MSK_MUSCLES = msk_targets.TAB09
MSK_SEGMENTS = msk_targets.TAB10


def model_file(config) -> str:
    """The OpenSim model of the msk stage, which the RTSA states edit."""
    return msk_targets.model_file(config)


def full_trial_files(config) -> list[str]:
    """The kinematics of every full-trial export, in the order of :func:`full_jobs`."""
    return [msk_targets.trial_file(config, t) for _, t in full_jobs(config)]


def full_geometry_outputs(config) -> list[str]:
    """The muscle paths of every full-trial export (the one geometry job of these states)."""
    return [GEOMETRY.format(state=s, trial=t) for s, t in full_jobs(config)]


def full_geometry_params(config) -> dict:
    """x axis and grid step of the full trials (what that job needs besides its jobs)."""
    return msk_targets.geometry_params(config, [t for _, t in full_jobs(config)])


def full_load_outputs(config) -> list[str]:
    """The load tables of the one load job of the full-trial states (surgery.model only)."""
    return msk_targets.job_load_tables(LOAD, full_jobs(config), [config["surgery"]["model"]])


def solver_params(config) -> dict:
    """How this stage's joint-load jobs solve: as the msk stage's (rtsa.msk.targets.solver_params)."""
    return msk_targets.solver_params(config)


def grid_trials(config) -> list[str]:
    """The trials of the safe-zone grid (one per motion of surgery.safe_zone.trials)."""
    return list(config["surgery"]["safe_zone"]["trials"].values())


def grid_trial_files(config) -> list[str]:
    return [msk_targets.trial_file(config, t) for t in grid_trials(config)]


def grid_x_axes(config) -> dict[str, str]:
    """The x axis of each grid trial (the grid's exports are taken at its angles)."""
    return {t: msk_targets.x_axis(config, t) for t in grid_trials(config)}


def grid_angles(config) -> dict:
    """The angles a grid export and the comparisons are taken at, and their tolerance."""
    sz = config["surgery"]["safe_zone"]
    return {"angles": sz["angles_deg"], "tolerance": sz["angle_tolerance_deg"]}


def grid_load_geometry(config) -> list[str]:
    """The muscle paths one grid-load job reads: the reference and every grid row of its trial
    (``{gtrial}``, the job's wildcard), reference first, rows by prolongation, then lateralisation."""
    prol, lat = grid_spec(config["surgery"])
    return [GRID_REFERENCE.replace("{trial}", "{gtrial}")] + [
        GRID_ROW.format(prol=fmt(p), lat=fmt(lt), trial="{gtrial}") for p in prol for lt in lat]


def grid_part_outputs(part) -> list[str]:
    """The files one grid-geometry job of ``part`` (:func:`grid_geometry_parts`) writes."""
    return [path for _, _, path in part]


def grid_part_jobs(part) -> list[tuple[str, str]]:
    """The (state, trial) exports of one grid-geometry job of ``part``, in its order."""
    return [(state, trial) for state, trial, _ in part]


def grid_part_rows(config, part) -> float:
    """How many grid rows (one prolongation: every lateralisation and trial) a grid-geometry job
    of ``part`` (:func:`grid_geometry_parts`) exports, the reference counted as a fraction of one."""
    _, lat = grid_spec(config["surgery"])
    return len(part) / (len(lat) * len(grid_trials(config)))


def enabled(config) -> bool:
    """The stage runs when the msk stage does: on its model (no switch of its own)."""
    return msk_targets.msk_enabled(config)


def all_outputs(config) -> list[str]:
    """What `all` builds of this stage: :func:`outputs` when it runs (:func:`enabled`)."""
    return outputs(config) if enabled(config) else []
