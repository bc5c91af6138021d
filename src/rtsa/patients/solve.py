"""One shoulder's own virtual RTSA (docs/patients.md): the surgery stage's RTSA edits with the
shoulder's measured COR shift (medial, inferior) and humerus prolongation (axial, lateral), the
same removed muscles, exported at the safe zone's postures and solved as the grid is.

* :func:`patient_parameters` - the four numbers of a shoulder from its geometry.json.
* :func:`patient_state` - the shoulder's state as a row of the surgery stage's states table.
* :func:`solve_patient` - its joint load at every angle of every safe-zone trial, both modes.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from rtsa.errors import InputDataError
from rtsa.surgery import export_at_angles, grid_load, rtsa_edits, targets as surgery_targets

PARAMETERS = ("cor_medial_mm", "cor_inferior_mm", "prolongation_axial_mm", "prolongation_lateral_mm")
SHOULDER_COLUMNS = ["shoulder_id", *surgery_targets.GRID_TRIAL_LOAD.columns]


def patient_parameters(result: dict, path=None) -> dict[str, float] | None:
    """The shoulder's COR shift and prolongation [mm] from its geometry.json (``result``), or None
    when its fit did not converge (the cohort leaves it out)."""
    if not result.get("converged", False):
        return None
    values = result.get("results", {})
    missing = [p for p in PARAMETERS if p not in values]
    if missing:
        raise InputDataError(path or "geometry.json", f"no result {missing}")
    out = {p: float(values[p]) for p in PARAMETERS}
    bad = [p for p, v in out.items() if not np.isfinite(v)]
    if bad:
        raise InputDataError(path or "geometry.json", f"result {bad} is not a number")
    return out


def state_name(shoulder: str) -> str:
    return f"patient_{shoulder}"


def patient_state(shoulder: str, params: dict[str, float], removed, carry_wraps=()) -> dict:
    """The shoulder's RTSA state as a row of ``rtsa.surgery.targets.STATES`` (edits as a list)."""
    edits = rtsa_edits(params["cor_medial_mm"], params["cor_inferior_mm"], params["prolongation_axial_mm"],
                       params["prolongation_lateral_mm"], remove=list(removed), carry_wraps=list(carry_wraps))
    return {"state": state_name(shoulder), "kind": "patient", **{p: params[p] for p in PARAMETERS},
            "removed_muscles": ",".join(removed), "parameter_source": f"geometry of {shoulder}", "edits": edits}


def solve_patient(shoulder: str, params: dict[str, float] | None, *, model_path, trial_files: dict[str, str],
                  x_axis: dict[str, str], angles, tolerance: float, arm_bodies, tab9: pd.DataFrame,
                  tab10: pd.DataFrame, model: str, constants: dict, solver: dict, equilibrium_coordinates,
                  removed_muscles, cor_carry_wraps=(), motions: dict[str, str], log=None) -> pd.DataFrame:
    """Joint load of the shoulder's own state at the angles of every trial of ``trial_files``
    (trial -> .mot), active and passive: the grid's columns (``surgery.GRID_TRIAL_LOAD``) with
    ``shoulder_id`` first. No rows when ``params`` is None (the fit did not converge)."""
    if params is None:
        return pd.DataFrame(columns=SHOULDER_COLUMNS)
    from rtsa.msk import ModelState, Poser, read_mot
    from rtsa.surgery import register_edits

    register_edits()
    row = patient_state(shoulder, params, removed_muscles, cor_carry_wraps)
    state = ModelState(row["state"], row["edits"])
    poser = Poser(model_path, arm_bodies, model_state=state)  # one model build for every trial
    geos = []
    for trial, mot in trial_files.items():
        geo = export_at_angles(model_path, state, mot, x_axis=x_axis[trial], angles=angles, tolerance=tolerance,
                               arm_bodies=arm_bodies, poser=poser, motion=read_mot(mot))
        geos.append(geo)
        if log is not None:
            log.info("%s %s: x = %s", row["state"], trial, geo.frames["x"].round(2).tolist())
    states = pd.DataFrame([{**row, "edits": ""}])
    table = grid_load(geos, tab9, tab10, model, constants, solver, equilibrium_coordinates, arm_bodies, states,
                      motions)
    table.insert(0, "shoulder_id", shoulder)
    return table[SHOULDER_COLUMNS]
