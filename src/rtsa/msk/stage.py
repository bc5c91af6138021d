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
from rtsa.msk.vocabulary import ABDUCTION, ACTIVE, FLEXION, MODES, SHRUG

MOTION_DESCRIPTION = {
    ABDUCTION: ("Starting from neutral position, humerus abducted to 90 deg in the coronal plane; "
                  "elbow fully extended", "Rotation around x-axis"),
    FLEXION: ("Starting from neutral position, humerus elevated to 90 deg in the sagittal plane; "
                "elbow fully extended", "Rotation around z-axis"),
    SHRUG: ("Starting from neutral position, shoulder raise; elbow fully extended",
              "Translation in +y axis"),
}
X_COLUMN = {"shoulder_elv": "shoulder_elv_deg", "arm_elevation": "arm_elevation_deg",
            "cor_displacement": "cor_displacement_mm"}


# --------------------------------------------------------------------------- Tab. 9, Tab. 10
MUSCLE_PARAMETER_SOURCES = ("table", "table_scaled", "model")


def scale_table_lengths(out: pd.DataFrame) -> pd.DataFrame:
    """``table_scaled``: Tab. 9's optimal fibre and tendon slack lengths scaled to the model's
    musculotendon length, the usual way to put generic parameters on a scaled model (as
    OpenSim's Scale tool does): per muscle one factor

        s = (l_opt,model cos(alpha) + l_slack,model) / (l_opt,Tab9 cos(alpha) + l_slack,Tab9),

    the musculotendon length at which the model's muscle is at optimal fibre length with a slack
    tendon over Tab. 9's, so Tab. 9's fibre-to-tendon ratio is kept and the optimum sits at the
    same musculotendon length as in the model. alpha is Tab. 9's pennation (kept, as f_max)."""
    out = out.copy()
    cos_a = np.cos(np.radians(out["pennation_deg"].to_numpy(float)))
    model_len = out["model_l_opt_m"].to_numpy(float) * cos_a + out["model_l_slack_m"].to_numpy(float)
    table_len = out["l_opt_m"].to_numpy(float) * cos_a + out["l_slack_m"].to_numpy(float)
    factor = model_len / table_len
    out["table_l_opt_m"] = out["l_opt_m"]
    out["table_l_slack_m"] = out["l_slack_m"]
    out["l_opt_m"] = out["l_opt_m"] * factor
    out["l_slack_m"] = out["l_slack_m"] * factor
    out["length_scale"] = factor
    return out


def muscle_parameters(model_path: str | Path, table_path: str | Path, source: str) -> pd.DataFrame:
    """Tab. 9 as used: f_max_N, l_opt_m, l_slack_m, pennation_deg from the table, the table
    scaled to the model's musculotendon lengths (:func:`scale_table_lengths`) or the model,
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
    elif source == "table_scaled":
        out = scale_table_lengths(out)
    elif source != "table":
        raise ValueError(f"muscle_parameters must be one of {MUSCLE_PARAMETER_SOURCES}, not {source!r}")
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
               arm_bodies: list[str], modes=MODES) -> dict[str, so.TrialResult]:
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


G = 9.80665  # standard gravity [m/s^2] (the model's gravity is 9.80665 as well)


def percent_body_weight(force_N, body_mass_kg: float | None):
    """A force in percent of the body weight m g (NaN without a body mass)."""
    if not body_mass_kg:
        return np.nan * np.asarray(force_N, float)
    return 100.0 * np.asarray(force_N, float) / (body_mass_kg * G)


def feasibility(geometries: list[Geometry], tab9_by_source: dict[str, pd.DataFrame], tab10: pd.DataFrame,
                models: list[str], constants: dict, solver_cfg: dict, equilibrium_coordinates: list[str],
                arm_bodies: list[str]) -> pd.DataFrame:
    """Which muscle-parameter setting lets each muscle model carry every active frame without
    reserve actuators: per source, model and trial, the frames and how many the muscles alone
    cannot balance (reserves off, ``converged`` False), with the largest residual."""
    cfg = {**solver_cfg, "reserve_optimal_force_Nm": 0.0}
    rows = []
    for source, tab9 in tab9_by_source.items():
        for name in models:
            for geo in geometries:
                t = solve_load(geo, tab9, tab10, name, constants, cfg, equilibrium_coordinates, arm_bodies,
                               modes=(ACTIVE,))[ACTIVE].table
                bad = ~t["converged"].astype(bool)
                rows.append({"muscle_parameters": source, "model": name, "trial": t["trial"].iat[0],
                             "frames": len(t), "infeasible": int(bad.sum()),
                             "max_residual_Nm": float(t["residual_Nm"].max()),
                             "solve_cpu_ms_per_frame": float(t["solve_cpu_ms"].mean())})
    out = pd.DataFrame(rows)
    tot = out.groupby(["muscle_parameters", "model"], sort=False)[["frames", "infeasible"]].sum().reset_index()
    tot["trial"] = "all"
    tot["max_residual_Nm"] = out.groupby(["muscle_parameters", "model"], sort=False)["max_residual_Nm"].max().to_numpy()
    tot["solve_cpu_ms_per_frame"] = np.nan
    out = pd.concat([out, tot[out.columns]], ignore_index=True)
    out["feasible_without_reserves"] = out["infeasible"] == 0
    return out


def load_summary(tables: list[pd.DataFrame], body_mass_kg: float | None = None) -> pd.DataFrame:
    """One row per state, model, trial and mode: frames, converged, residual, peak load (also in
    percent body weight with ``body_mass_kg``), reserve usage (frames flagged, largest reserve
    torque and its fraction of the gravity torque) and the solver's time per frame."""
    rows = []
    for t in tables:
        i = int(t["R_N"].to_numpy().argmax())
        flag = t["reserve_flag"].astype(bool) if "reserve_flag" in t else pd.Series(False, index=t.index)
        rows.append({
            "state": t["state"].iat[0], "model": t["model"].iat[0], "trial": t["trial"].iat[0],
            "mode": t["mode"].iat[0], "frames": len(t), "converged": int(t["converged"].sum()),
            "not_converged": int((~t["converged"].astype(bool)).sum()),
            "max_residual_Nm": float(t["residual_Nm"].max()),
            "peak_R_N": float(t["R_N"].iat[i]), "x_at_peak": float(t["x"].iat[i]),
            "mean_R_N": float(t["R_N"].mean()),
            "peak_R_pct_bw": percent_body_weight(float(t["R_N"].iat[i]), body_mass_kg),
            "reserve_flagged": int(flag.sum()),
            "max_reserve_Nm": float(t["reserve_norm_Nm"].max()) if "reserve_norm_Nm" in t else np.nan,
            "max_reserve_fraction": float(t["reserve_fraction"].max()) if "reserve_fraction" in t else np.nan,
            "solve_ms_per_frame": float(t["solve_ms"].mean()) if "solve_ms" in t else np.nan,
            "solve_cpu_ms_per_frame": float(t["solve_cpu_ms"].mean()) if "solve_cpu_ms" in t else np.nan,
        })
    return pd.DataFrame(rows)
