"""File names and target lists of the msk stage, from the config (used by workflow/rules/msk.smk).

Plain functions of the config dict so that the rule file holds rules only. The stage knows
nothing of the stages that read its files: a stage that needs its anatomical load tables of
further muscle models says which (``rtsa.surgery.targets.msk_models``), and the workflow passes
them to :func:`load_models` (workflow/rules/common.smk)."""

from __future__ import annotations

from itertools import product
from pathlib import Path

from rtsa.msk.vocabulary import MODELS, MODES

MSK = "results/msk"
GEOMETRY = MSK + "/geometry/{state}/{trial}.parquet"
LOAD = MSK + "/load/{state}/{model}/{trial}_{mode}.tsv"
TAB08 = f"{MSK}/tab08_motions.tsv"
TAB09 = f"{MSK}/tab09_muscles.tsv"
TAB10 = f"{MSK}/tab10_segments.tsv"
CURVES = f"{MSK}/curves/force_length.tsv"
SUMMARY = f"{MSK}/load_summary.tsv"
OPENSIM_COMPARISON = f"{MSK}/opensim_comparison.tsv"
FEASIBILITY = f"{MSK}/feasibility.tsv"
PUBLISHED = f"{MSK}/published_comparison.tsv"
OPENSIM_FRAMES = MSK + "/opensim/{trial}.tsv"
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


def outputs(config) -> list[str]:
    return [TAB08, TAB09, TAB10, CURVES, SUMMARY, PUBLISHED] + load_tables(config)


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
