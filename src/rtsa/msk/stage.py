"""Stage-level functions of the msk stage (what the workflow scripts call).

Tables in, tables out: the parameter tables actually used (Tab. 9, Tab. 10), the motions
table (Tab. 8), the force-length curves of Fig. 64-68, the per-trial joint load and its
summary. Only :func:`muscle_parameters` and :func:`segment_parameters` open the OpenSim model
(for the model's own values); everything else works on cached files.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from rtsa.errors import InputDataError
from rtsa.msk import muscles as mu
from rtsa.msk import solver as so
from rtsa.msk.io import Geometry, read_muscle_table, read_segment_table

MOTION_DESCRIPTION = {
    "abduction": ("Starting from neutral position, humerus abducted to 90 deg in the coronal plane; "
                  "elbow fully extended", "Rotation around x-axis"),
    "flexion": ("Starting from neutral position, humerus elevated to 90 deg in the sagittal plane; "
                "elbow fully extended", "Rotation around z-axis"),
    "shrug": ("Starting from neutral position, shoulder raise; elbow fully extended",
              "Translation in +y axis"),
}
X_COLUMN = {"shoulder_elv": "shoulder_elv_deg", "arm_elevation": "arm_elevation_deg",
            "cor_displacement": "cor_displacement_mm"}


# --------------------------------------------------------------------------- Tab. 9, Tab. 10
def muscle_parameters(model_path: str | Path, table_path: str | Path, source: str) -> pd.DataFrame:
    """Tab. 9 as used: f_max_N, l_opt_m, l_slack_m, pennation_deg from the table or the model,
    with the model's own values beside (model_*) and the source of the used values."""
    from rtsa.msk.osim import load_model, model_muscle_parameters

    table = read_muscle_table(table_path)
    model, _ = load_model(model_path)
    mm = model_muscle_parameters(model)
    missing = sorted(set(mm.index) - set(table.index))
    if missing:
        raise InputDataError(table_path, f"no row for the model's muscle(s) {missing}")
    unknown = sorted(set(table.index) - set(mm.index))
    if unknown:
        raise InputDataError(table_path, f"muscle(s) {unknown} are not in the model {model_path}")
    out = table.loc[list(mm.index)].reset_index(drop=True).copy()
    for col in ("f_max_N", "l_opt_m", "l_slack_m", "pennation_deg", "min_control"):
        out[f"model_{col}"] = mm[col].to_numpy()
    out["table_f_max_N"] = out["f_max_N"]
    if source == "model":
        for col in ("f_max_N", "l_opt_m", "l_slack_m", "pennation_deg"):
            out[col] = out[f"model_{col}"]
    elif source != "table":
        raise ValueError(f"muscle_parameters must be 'table' or 'model', not {source!r}")
    out["parameter_source"] = source
    return out


def segment_parameters(model_path: str | Path, table_path: str | Path, source: str) -> pd.DataFrame:
    """Tab. 10 as used: every body of the model, mass from the table where listed (source
    'table') or the model's, centre of mass from the model (body frame)."""
    from rtsa.msk.osim import load_model

    table = read_segment_table(table_path)
    model, _ = load_model(model_path)
    rows = []
    names = []
    for b in model.getBodySet():
        com = b.getMassCenter().to_numpy()
        names.append(b.getName())
        in_table = b.getName() in table.index
        use_table = in_table and source == "table"
        rows.append({
            "body": b.getName(),
            "mass_kg": float(table.loc[b.getName(), "mass_kg"]) if use_table else float(b.getMass()),
            "model_mass_kg": float(b.getMass()),
            "mass_source": "table" if use_table else "model",
            "com_x_m": com[0], "com_y_m": com[1], "com_z_m": com[2],
        })
    unknown = sorted(set(table.index) - set(names))
    if unknown:
        raise InputDataError(table_path, f"bodies {unknown} are not in the model {model_path}")
    return pd.DataFrame(rows)


def motions_table(frames: dict[str, pd.DataFrame], trials: dict[str, str]) -> pd.DataFrame:
    """Tab. 8: per trial the motion, its description and the range covered by the frames."""
    rows = []
    for trial, f in frames.items():
        motion = trials[trial]
        desc, glen = MOTION_DESCRIPTION[motion]
        rows.append({
            "trial": trial, "motion": motion, "description": desc, "glenoid_motion": glen,
            "x_axis": f["x_axis"].iat[0], "frames": len(f),
            "x_min": f["x"].min(), "x_max": f["x"].max(),
            "shoulder_elv_min_deg": f["shoulder_elv_deg"].min(),
            "shoulder_elv_max_deg": f["shoulder_elv_deg"].max(),
            "arm_elevation_min_deg": f["arm_elevation_deg"].min(),
            "arm_elevation_max_deg": f["arm_elevation_deg"].max(),
            "cor_displacement_max_mm": f["cor_displacement_mm"].max(),
            "duration_raising_s": f["time"].max() - f["time"].min(),
        })
    return pd.DataFrame(rows)


# --------------------------------------------------------------------------- Fig. 64-68
def muscle_params(tab9: pd.DataFrame, names=None) -> mu.MuscleParams:
    df = tab9.set_index("muscle", drop=False)
    if names is not None:
        missing = [n for n in names if n not in df.index]
        if missing:
            raise ValueError(f"muscles {missing} not in the parameter table")
        df = df.loc[list(names)]
    return mu.MuscleParams.from_table(df)


def force_length_curves(tab9: pd.DataFrame, muscle: str, models: list[str], constants: dict,
                        l_range, strain_max: float, points: int) -> pd.DataFrame:
    """Long table: model, element (CE at 100 % activation, PEE, total, SEE), x and force
    (``l_range``, ``strain_max``, ``points``: config msk.curves).

    CE/PEE/total are over l_CE / l_CE_opt; SEE over tendon strain (l_SEE / l_SEE_slack - 1)."""
    p = muscle_params(tab9, [muscle])
    lnorm = np.linspace(l_range[0], l_range[1], points)
    strain = np.linspace(0.0, strain_max, points)
    l_ce = lnorm[:, None] * p.l_opt
    l_see = (1.0 + strain[:, None]) * p.l_slack
    parts = []
    for name in models:
        m = mu.make_model(name, p, constants[name])
        fce = m.ce(l_ce)[0][:, 0]
        fpe = m.pee(l_ce)[0][:, 0]
        fse = m.see(l_see)[0][:, 0]
        for element, x, f, xq in (("CE", lnorm, fce, "l_norm"), ("PEE", lnorm, fpe, "l_norm"),
                                  ("total", lnorm, fce + fpe, "l_norm"), ("SEE", strain, fse, "strain")):
            parts.append(pd.DataFrame({"model": name, "element": element, "x_quantity": xq,
                                       "x": x, "force_N": f}))
    out = pd.concat(parts, ignore_index=True)
    out.insert(0, "muscle", muscle)
    return out


# --------------------------------------------------------------------------- joint load
def solve_load(geo: Geometry, tab9: pd.DataFrame, tab10: pd.DataFrame, model_name: str,
               constants: dict, solver_cfg: dict, equilibrium_coordinates: list[str],
               arm_bodies: list[str], modes=("active", "passive")) -> dict[str, so.TrialResult]:
    """Active and passive joint load of one trial, state and muscle model."""
    p = muscle_params(tab9, geo.muscles)
    model = mu.make_model(model_name, p, constants[model_name])
    masses = tab10.set_index("body")["mass_kg"]
    opts = so.SolverOptions.from_config(solver_cfg, equilibrium_coordinates=list(equilibrium_coordinates),
                                        arm_bodies=list(arm_bodies))
    out = {}
    for mode in modes:
        res = so.solve_trial(geo, model, masses, opts, mode)
        res.table.insert(0, "mode", mode)
        res.table.insert(0, "model", model_name)
        res.table.insert(0, "trial", geo.frames["trial"].iat[0])
        res.table.insert(0, "state", geo.frames["state"].iat[0])
        out[mode] = res
    return out


def load_summary(tables: list[pd.DataFrame]) -> pd.DataFrame:
    """One row per state, model, trial and mode: frames, converged, residual, peak load."""
    rows = []
    for t in tables:
        i = int(t["R_N"].to_numpy().argmax())
        rows.append({
            "state": t["state"].iat[0], "model": t["model"].iat[0], "trial": t["trial"].iat[0],
            "mode": t["mode"].iat[0], "frames": len(t), "converged": int(t["converged"].sum()),
            "not_converged": int((~t["converged"].astype(bool)).sum()),
            "max_residual_Nm": float(t["residual_Nm"].max()),
            "peak_R_N": float(t["R_N"].iat[i]), "x_at_peak": float(t["x"].iat[i]),
            "mean_R_N": float(t["R_N"].mean()),
            "solve_ms_per_frame": float(t["solve_ms"].mean()) if "solve_ms" in t else np.nan,
            "solve_cpu_ms_per_frame": float(t["solve_cpu_ms"].mean()) if "solve_cpu_ms" in t else np.nan,
        })
    return pd.DataFrame(rows)
