"""File names and targets of the virtual-RTSA stage, from the config (used by
workflow/rules/surgery.smk, so that the rule file holds rules only)."""

from __future__ import annotations

from rtsa.surgery.states import fmt, grid_spec, grid_state


SURGERY = "results/surgery"
MODES = ("active", "passive")


def load_table(state: str, trial: str, mode: str, model: str) -> str:
    """Load table of a state: the msk stage's for 'anatomical', this stage's otherwise."""
    base = "results/msk" if state == "anatomical" else SURGERY
    return f"{base}/load/{state}/{model}/{trial}_{mode}.tsv"


def comparison_loads(config: dict, state: str) -> list[str]:
    s = config["surgery"]
    return [load_table(state, t, m, s["model"]) for t in s["comparison_trials"].values() for m in MODES]


def full_states(config: dict) -> dict[str, list[str]]:
    """Full-trial states -> their trials (grid states are exported at the angles only)."""
    comp = config["surgery"]["comparison_trials"]
    return {"no_rc": list(comp.values()), "rtsa": list(comp.values()),
            "fig107_a": [comp["abduction"]], "fig107_b": [comp["abduction"]]}


def state_config(config: dict) -> dict:
    """The part of the surgery config that defines the states (what states.tsv depends on)."""
    s = config["surgery"]
    return {"parameters": s["parameters"], "removed_muscles": s["removed_muscles"],
            "cor_carry_wraps": s["cor_carry_wraps"], "fig107": s["fig107"],
            "safe_zone": {k: s["safe_zone"][k] for k in ("prolongation_mm", "lateral_mm")}}


def grid_row_jobs(config: dict, prol: str) -> list[tuple[str, str]]:
    """(state, trial) of one grid row (one prolongation), in the rule's output order."""
    _, lat = grid_spec(config["surgery"])
    trials = list(config["surgery"]["safe_zone"]["trials"].values())
    return [(grid_state(float(prol), lt), t) for lt in lat for t in trials]


def figure_specs(config: dict) -> dict[str, tuple]:
    """fig -> (stem, kind, motion, extra) of Fig. 91-107."""
    s = config["surgery"]
    figs = {}
    for i, motion in enumerate(["abduction", "flexion", "shrug"]):
        figs[f"fig{91 + i}"] = (f"fig{91 + i}_surgery_no_rc_{motion}", "load", motion, "no_rc")
        figs[f"fig{94 + i}"] = (f"fig{94 + i}_surgery_rtsa_{motion}", "load", motion, "rtsa")
        figs[f"fig{97 + i}"] = (f"fig{97 + i}_surgery_components_{motion}", "components", motion, "rtsa")
    figs["fig100"] = ("fig100_surgery_muscle_forces_abduction", "muscles", "abduction", "rtsa")
    for i, motion in enumerate(["abduction", "flexion"]):
        if motion not in s["safe_zone"]["trials"]:
            continue
        for k, angle in enumerate(s["safe_zone"]["angles_deg"][:3]):
            n = 101 + 3 * i + k
            figs[f"fig{n}"] = (f"fig{n}_safe_zone_{motion}_{fmt(angle).replace('.', 'p')}deg", "safe_zone",
                               motion, float(angle))
    figs["fig107"] = ("fig107_surgery_muscle_forces_prolongation", "fig107", "abduction", None)
    return dict(sorted(figs.items(), key=lambda kv: int(kv[0][3:])))


def figure_inputs(config: dict, kind: str, motion: str, extra) -> dict[str, str]:
    s = config["surgery"]
    model = s["model"]
    states = f"{SURGERY}/states.tsv"
    if kind == "load":
        return {"comparison": f"{SURGERY}/comparison_{extra}.tsv"}
    if kind == "components":
        return {"comparison": f"{SURGERY}/comparison_rtsa.tsv"}
    if kind == "safe_zone":
        return {"grid": f"{SURGERY}/grid_load.tsv", "states": states}
    trial = s["comparison_trials"][motion]
    if kind == "muscles":
        return {"before": load_table("anatomical", trial, "active", model),
                "after": load_table("rtsa", trial, "active", model)}
    return {"a": load_table("fig107_a", trial, "active", model), "b": load_table("fig107_b", trial, "active", model),
            "states": states}


def config_problems(config: dict) -> list[str]:
    """Inconsistencies between the surgery and msk sections, as messages (empty = fine)."""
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
