"""File names and target lists of the msk stage, from the config (used by workflow/rules/msk.smk).

Plain functions of the config dict so that the rule file holds rules only. The stage knows
nothing of the stages that read its files: a stage that needs its anatomical load tables of
further muscle models says which (``rtsa.surgery.targets.msk_models``), and the workflow passes
them to :func:`load_models` (workflow/rules/common.smk)."""

from __future__ import annotations

from itertools import product
from pathlib import Path

from rtsa.io import BOOL, FLOAT, INT, NUMBER, STR, Table
from rtsa.msk.vocabulary import MODELS, MODES

MSK = "results/msk"
GEOMETRY = MSK + "/geometry/{state}/{trial}.parquet"
# the joint load of one state, muscle model, trial and mode, per frame (the surgery stage's load
# tables are of the same form): the arm's angles (x is the trial's x axis, on its grid: whole
# degrees or not), the reaction force, the solver's state, the reserve torque per equilibrium
# coordinate, each muscle's activation and force, the solver's time
LOAD = Table(MSK + "/load/{state}/{model}/{trial}_{mode}.tsv", "frame of a trial solved with one muscle model and "
             "mode (active or passive) in one model state", {
    "state": STR, "trial": STR, "model": STR, "mode": STR, "frame": INT, "x": NUMBER, "shoulder_elv_deg": NUMBER,
    "arm_elevation_deg": NUMBER, "cor_displacement_mm": FLOAT, "R_N": FLOAT, "Rx_N": FLOAT, "Ry_N": FLOAT,
    "Rz_N": FLOAT, "converged": BOOL, "residual_Nm": FLOAT, "iterations": INT, "reserve_norm_Nm": FLOAT,
    "gravity_torque_Nm": FLOAT, "reserve_fraction": FLOAT, "reserve_flag": BOOL, "reserve_Nm:{coordinate}": FLOAT,
    "a:{muscle}": FLOAT, "F:{muscle}": FLOAT, "solve_ms": FLOAT, "solve_cpu_ms": FLOAT})
TAB08 = Table(f"{MSK}/tab08_motions.tsv", "trial (Tab. 8): its motion and the range of the exported frames", {
    "trial": STR, "motion": STR, "description": STR, "glenoid_motion": STR, "x_axis": STR, "frames": INT,
    "x_min": NUMBER, "x_max": NUMBER, "shoulder_elv_min_deg": NUMBER, "shoulder_elv_max_deg": NUMBER,
    "arm_elevation_min_deg": NUMBER, "arm_elevation_max_deg": NUMBER, "cor_displacement_max_mm": FLOAT,
    "duration_raising_s": FLOAT})
TAB09 = Table(f"{MSK}/tab09_muscles.tsv", "muscle (Tab. 9): the parameters the solver uses and their source", {
    "muscle": STR, "label": STR, "group": STR, "f_max_N": FLOAT, "l_opt_m": FLOAT, "l_slack_m": FLOAT,
    "pennation_deg": NUMBER, "vdh_bundles": STR, "excluded_rtsa": BOOL, "model_f_max_N": FLOAT,
    "model_l_opt_m": FLOAT, "model_l_slack_m": FLOAT, "model_pennation_deg": NUMBER, "model_min_control": FLOAT,
    "table_f_max_N": FLOAT, "parameter_source": STR})
TAB10 = Table(f"{MSK}/tab10_segments.tsv", "body (Tab. 10): the mass the solver uses, its source, its centre of mass", {
    "body": STR, "mass_kg": FLOAT, "model_mass_kg": FLOAT, "mass_source": STR, "com_x_m": FLOAT, "com_y_m": FLOAT,
    "com_z_m": FLOAT})
CURVES = Table(f"{MSK}/curves/force_length.tsv", "point of a force-length curve of one muscle, model and element "
               "(Fig. 64-68)", {"muscle": STR, "model": STR, "element": STR, "x_quantity": STR, "x": FLOAT,
                                "force_N": FLOAT})
SUMMARY = Table(f"{MSK}/load_summary.tsv", "load table (state, model, trial, mode): convergence, peak and mean load, "
                "reserve use, solver time", {
    "state": STR, "model": STR, "trial": STR, "mode": STR, "frames": INT, "converged": INT, "not_converged": INT,
    "max_residual_Nm": FLOAT, "peak_R_N": FLOAT, "x_at_peak": NUMBER, "mean_R_N": FLOAT, "peak_R_pct_bw": FLOAT,
    "reserve_flagged": INT, "max_reserve_Nm": FLOAT, "max_reserve_fraction": FLOAT, "solve_ms_per_frame": FLOAT,
    "solve_cpu_ms_per_frame": FLOAT})
# on demand: OpenSim's StaticOptimization and JointReaction against the solver, per trial (the
# summary's differences of one muscle's force, F_<muscle>_..., and a Pearson r where both vary)
_DIFFERENCES = {f"{q}_{d}": FLOAT for q in ("R_N", "Rx_N", "Ry_N", "Rz_N", "F_{muscle}")
                for d in ("mean_diff", "rms_diff", "max_abs_diff", "rms_rel_to_peak", "pearson_r")}
OPENSIM_COMPARISON = Table(f"{MSK}/opensim_comparison.tsv", "trial solved by OpenSim and by the solver: the "
                           "differences of the load and of one muscle's force, the times", {
    "trial": STR, "model": STR, "activation_floor": FLOAT, "tendon": STR, "passive_fibre": BOOL, "frames": INT,
    **_DIFFERENCES, "osim_so_ms_per_frame": FLOAT, "osim_jr_ms_per_frame": FLOAT, "ours_ms_per_frame": FLOAT,
    "osim_so_cpu_ms_per_frame": FLOAT, "ours_cpu_ms_per_frame": FLOAT, "ours_converged": INT,
    "speed_ratio_so_over_ours": FLOAT, "cpu_speed_ratio_so_over_ours": FLOAT},
    optional=[c for c in _DIFFERENCES if c.endswith("pearson_r") and "{" not in c])
FEASIBILITY = Table(f"{MSK}/feasibility.tsv", "muscle-parameter source, model and trial (or all trials): the active "
                    "frames the muscles cannot carry without reserve actuators", {
    "muscle_parameters": STR, "model": STR, "trial": STR, "frames": INT, "infeasible": INT,
    "max_residual_Nm": FLOAT, "solve_cpu_ms_per_frame": FLOAT, "feasible_without_reserves": BOOL})
PUBLISHED = Table(f"{MSK}/published_comparison.tsv", "published finding of the chapter beside its regenerated value "
                  "(the files and columns it read, the basis compared and the rule that judged it)", {
    "chapter": STR, "finding": STR, "thesis": STR, "published": STR, "regenerated": STR, "agrees": STR, "note": STR,
    "thesis_reason": STR, "files": STR, "columns": STR, "basis": STR, "rule": STR})
OPENSIM_FRAMES = Table(MSK + "/opensim/{trial}.tsv", "frame of a trial solved by the solver (ours_) and by OpenSim "
                       "(osim_): the load and one muscle's force and activation", {
    "time": FLOAT, "x": NUMBER, "shoulder_elv_deg": NUMBER, "arm_elevation_deg": NUMBER, "cor_displacement_mm": FLOAT,
    **{f"{who}_{c}": FLOAT for c in ("R_N", "Rx_N", "Ry_N", "Rz_N", "F:{muscle}", "a:{muscle}")
       for who in ("ours", "osim")}, "ours_converged": BOOL})
# the three largest disagreements with the thesis under variants of the settings, one changed at a
# time (rtsa.msk.variants): the thesis's values, the run's settings, each variant
VARIANTS = Table(f"{MSK}/variants.tsv", "variant of the settings (one changed from the run's, or the thesis's "
                 "values): the load at 90 deg of abduction, flexion against abduction, the RTSA change in flexion", {
    "variant": STR, "setting": STR, "muscle_parameters": STR, "angle": STR, "abduction_90_N": FLOAT,
    "abduction_90_trials": NUMBER, "abduction_peak_N": FLOAT, "flexion_peak_N": FLOAT, "flexion_over_abduction": FLOAT,
    "rtsa_flexion_change_pct": FLOAT, "frames": NUMBER, "not_converged": NUMBER, "reserve_dominated": NUMBER,
    "max_reserve_fraction": FLOAT, "cpu_s": FLOAT, "basis": STR, "sentence": STR})
CURVE_MODELS = MODELS  # the four Hill-type models; Fig. 64-68 show all four, whatever msk.models runs


def msk_enabled(config) -> bool:
    """The musculoskeletal stages (this one and the virtual RTSA built on it) run only with a model
    directory configured (data.msk.model_dir); an empty value skips them and the document states
    that no model was configured."""
    return bool(config["data"]["msk"]["model_dir"])


def model_file(config) -> str:
    d = config["data"]["msk"]
    return str(Path(d["model_dir"]) / d["model_file"])


def trial_file(config, trial: str) -> str:
    d = config["data"]["msk"]
    return str(Path(d["model_dir"]) / d["trial_pattern"].format(trial=trial))


def x_axis(config, trial: str) -> str:
    m = config["msk"]
    return m["x_axis"][m["trials"][trial]]


def trials_of(config, motion: str) -> list[str]:
    return [t for t, m in config["msk"]["trials"].items() if m == motion]


def load_tables(config, states=None, models=None, trials=None, modes=MODES) -> list[str]:
    m = config["msk"]
    return [LOAD.format(state=s, model=mo, trial=t, mode=md)
            for s, mo, t, md in product(states or m["load_states"], models or m["models"],
                                        trials or list(m["trials"]), modes)]


def load_models(config, extra=()) -> list[str]:
    """The muscle models a joint-load job of this stage solves: msk.models, then those of
    ``extra`` not among them (the models whose anatomical load tables a later stage reads: the
    virtual RTSA's comparisons, ``rtsa.surgery.targets.msk_models``)."""
    models = list(config["msk"]["models"])
    return models + [m for m in dict.fromkeys(extra) if m not in models]


def job_load_tables(pattern: str, jobs, models) -> list[str]:
    """The load tables one joint-load job writes: for each (state, trial) of ``jobs``, each model
    and mode, ``pattern`` (LOAD or the surgery stage's) filled in; a state or trial may be a
    wildcard such as ``"{trial}"``. The order is the one the job solves them in."""
    return [pattern.format(state=s, model=m, trial=t, mode=md) for s, t in jobs for m in models for md in MODES]


def geometry_params(config, trials) -> dict:
    """x axis and grid step per trial (what a geometry job needs besides its jobs)."""
    m = config["msk"]
    return {"x_axis": {t: x_axis(config, t) for t in trials},
            "step": {t: m["step"][x_axis(config, t)] for t in trials}}


def figure_load_inputs(config, motion: str, kind: str) -> list[str]:
    """Load tables of Fig. 82-84 (models), 85-87 (muscles) and 88-90 (trials)."""
    m = config["msk"]
    ref = m["reference_model"]
    if kind == "models":
        return load_tables(config, ["anatomical"], m["models"], [m["figure_trial"][motion]])
    if kind == "muscles":
        return load_tables(config, ["anatomical"], [ref], [m["figure_trial"][motion]])
    return load_tables(config, ["anatomical"], [ref], trials_of(config, motion))


def solver_params(config) -> dict:
    """How every joint-load job solves (this stage's and the virtual-RTSA stage's)."""
    m = config["msk"]
    return {"constants": m["muscle_models"], "solver": m["solver"],
            "equilibrium_coordinates": m["equilibrium_coordinates"], "arm_bodies": m["arm_bodies"]}


def published_inputs(config) -> list[str]:
    """Load tables the published-findings rows of the joint-load chapter read (anatomical
    state, every model and trial, active and passive)."""
    return load_tables(config, ["anatomical"])


def variant_trials(config) -> list[str]:
    """The anatomical trials the variants solve: every abduction and flexion trial (the basis of the
    comparison rows they explain)."""
    return [t for t, m in config["msk"]["trials"].items() if m in ("abduction", "flexion")]


def variant_params(config) -> dict:
    """The msk settings the variants read (rtsa.msk.variants.variants' ``msk``)."""
    m = config["msk"]
    keys = ("trials", "x_axis", "muscle_parameters", "reference_model", "solver", "muscle_models",
            "equilibrium_coordinates", "arm_bodies", "published", "variants")
    return {k: m[k] for k in keys}


def outputs(config) -> list[str]:
    return [TAB08, TAB09, TAB10, CURVES, SUMMARY, PUBLISHED, VARIANTS] + load_tables(config)


def raw_inputs(config) -> list[str]:
    return [model_file(config)] + [trial_file(config, t) for t in config["msk"]["trials"]]


def data_problems(config) -> list[str]:
    """Missing model or trial files, as messages (empty = fine). Checked only when a job that
    reads them is planned (the rules' model input), so a target that needs no OpenSim data
    runs without them."""
    from rtsa.msk.io import check_msk_inputs

    return check_msk_inputs(model_file(config), {t: trial_file(config, t) for t in config["msk"]["trials"]})


def config_problems(config) -> list[str]:
    """Inconsistent msk config, as messages (empty = fine); checked at start (rtsa.configcheck)
    when the stage runs (:func:`msk_enabled`)."""
    if not msk_enabled(config):
        return []
    m = config["msk"]
    problems = []
    for motion, trial in m["figure_trial"].items():
        if trial not in m["trials"]:
            problems.append(f"config msk.figure_trial.{motion}: {trial} is not one of msk.trials")
    for s in m["load_states"]:
        if s not in m["states"]:
            problems.append(f"config msk.load_states: {s} is not defined in msk.states")
    for t in m["opensim_comparison"]["trials"]:
        if t not in m["trials"]:
            problems.append(f"config msk.opensim_comparison.trials: {t} is not one of msk.trials")
    return problems


# --------------------------------------------------------------------------- what the rules read and write
#: the working folder of the on-demand OpenSim comparison (its setup and result files)
OPENSIM_WORK = f"{MSK}/opensim/work"


def all_outputs(config) -> list[str]:
    """What `all` builds of this stage: :func:`outputs` when a model is configured (:func:`msk_enabled`)."""
    return outputs(config) if msk_enabled(config) else []


def all_raw_inputs(config) -> list[str]:
    """The raw inputs the document records checksums of: :func:`raw_inputs` when the stage runs."""
    return raw_inputs(config) if msk_enabled(config) else []
