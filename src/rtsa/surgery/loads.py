"""Joint load of the virtual-RTSA states (thesis 5.5-5.6; docs/surgery.md).

* :func:`export_at_angles` - geometry of a trial at a few elevation angles only (grid states).
* :func:`grid_load` / :func:`safe_zone` - the safe-zone grid and its summary table.
* :func:`compare_loads` / :func:`comparison_summary` - before/after tables of Fig. 91-100.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from rtsa.errors import InputDataError
from rtsa.msk import ABDUCTION, FLEXION
from rtsa.surgery.states import fmt


# --------------------------------------------------------------------------- geometry at angles
def export_at_angles(model_path, state, mot_path, *, x_axis: str, angles, tolerance: float,
                     arm_bodies, poser=None, motion=None):
    """Geometry of ``state`` at the frames where the raising phase first reaches each angle.

    An angle above the trial's maximum (e.g. 90 deg when flexion peaks at 88.9 deg) but within
    ``tolerance`` is taken at the maximum; the frames table gets ``target_x`` (the requested
    angle) beside ``x`` (the angle used). Further outside: InputDataError. ``motion``: the trial
    as read from ``mot_path`` (``rtsa.msk.io.read_mot``) when the caller has read it already."""
    from rtsa.msk import Poser, coordinate_values, export_trial, read_mot, x_values

    poser = poser or Poser(model_path, arm_bodies, model_state=state)
    motion = read_mot(mot_path) if motion is None else motion
    x = x_values(poser, coordinate_values(motion, poser.idx), x_axis)
    rising = x[: int(np.argmax(x)) + 1]
    lo, hi = float(rising[0]), float(rising.max())
    targets = np.asarray(sorted(float(a) for a in angles))
    used = []
    for a in targets:
        if a < lo - tolerance or a > hi + tolerance:
            raise InputDataError(mot_path, f"{x_axis} = {a:g} is outside the raising phase "
                                           f"[{lo:.2f}, {hi:.2f}] by more than {tolerance:g}")
        used.append(min(max(a, lo), hi))
    # the x axis just computed on this poser and trial: the trial is posed frame by frame once
    geo = export_trial(model_path, mot_path, x_axis=x_axis, step=1.0, at=used, arm_bodies=arm_bodies,
                       poser=poser, x=x, motion=motion)
    geo.frames.insert(geo.frames.columns.get_loc("x"), "target_x", targets)
    return geo


# --------------------------------------------------------------------------- grid load
def grid_load(items, tab9, tab10, model_name: str, constants: dict, solver_cfg: dict,
              equilibrium_coordinates, arm_bodies, states: pd.DataFrame, motions: dict[str, str]) -> pd.DataFrame:
    """Joint load of every grid geometry (list of Geometry objects with ``target_x``).

    Long table: state, kind, prolongation_axial_mm, prolongation_lateral_mm, trial, motion,
    mode, angle_deg (requested), x (used), R_N, Rx_N, Ry_N, Rz_N, converged, residual_Nm,
    reserve_norm_Nm, reserve_fraction, reserve_flag (msk solver)."""
    from rtsa.msk import solve_load

    st = states.set_index("state")
    parts = []
    for geo in items:
        name = geo.frames["state"].iat[0]
        trial = geo.frames["trial"].iat[0]
        res = solve_load(geo, tab9, tab10, model_name, constants, solver_cfg, equilibrium_coordinates,
                         arm_bodies)
        for mode, r in res.items():
            t = r.table
            parts.append(pd.DataFrame({
                "state": name, "kind": st.loc[name, "kind"],
                "prolongation_axial_mm": st.loc[name, "prolongation_axial_mm"],
                "prolongation_lateral_mm": st.loc[name, "prolongation_lateral_mm"],
                "cor_medial_mm": st.loc[name, "cor_medial_mm"], "cor_inferior_mm": st.loc[name, "cor_inferior_mm"],
                "parameter_source": st.loc[name, "parameter_source"],
                "trial": trial, "motion": motions[trial], "model": model_name, "mode": mode,
                "angle_deg": geo.frames["target_x"].to_numpy(), "x": t["x"].to_numpy(),
                "R_N": t["R_N"], "Rx_N": t["Rx_N"], "Ry_N": t["Ry_N"], "Rz_N": t["Rz_N"],
                "converged": t["converged"], "residual_Nm": t["residual_Nm"],
                "reserve_norm_Nm": t["reserve_norm_Nm"], "reserve_fraction": t["reserve_fraction"],
                "reserve_flag": t["reserve_flag"],
            }))
    return pd.concat(parts, ignore_index=True)


def _largest_safe(p: np.ndarray, load: np.ndarray, ref: float) -> tuple[float, str]:
    """Largest prolongation with load <= ref along one lateral column (p ascending).

    Between the last safe grid value and the next unsafe one the crossing is interpolated
    linearly. Returns (value, note); NaN when no grid value is safe."""
    safe = load <= ref
    if not safe.any():
        return float("nan"), "no grid prolongation below the anatomical load"
    i = int(np.nonzero(safe)[0].max())
    gap = "" if safe[: i + 1].all() else "; some smaller prolongations are above the anatomical load"
    if i == len(p) - 1:
        return float(p[i]), "safe up to the grid's largest prolongation" + gap
    l0, l1 = load[i], load[i + 1]
    w = 0.0 if l1 == l0 else (ref - l0) / (l1 - l0)
    return float(p[i] + np.clip(w, 0.0, 1.0) * (p[i + 1] - p[i])), "interpolated crossing" + gap


def safe_zone(grid: pd.DataFrame) -> pd.DataFrame:
    """Per motion, angle and mode: the anatomical load, the largest prolongation below it at
    lateralisation 0 and at the best lateralisation (the one allowing the largest)."""
    ref = grid[grid["kind"] == "grid_reference"]
    g = grid[grid["kind"] == "grid"]
    rows = []
    for (motion, angle, mode), sub in g.groupby(["motion", "angle_deg", "mode"], sort=True):
        r = ref[(ref["motion"] == motion) & (ref["angle_deg"] == angle) & (ref["mode"] == mode)]
        if r.empty:
            raise ValueError(f"no anatomical reference load for {motion} {angle} {mode}")
        ref_load = float(r["R_N"].mean())
        table = sub.groupby(["prolongation_lateral_mm", "prolongation_axial_mm"])["R_N"].mean().unstack(0)
        table = table.sort_index()
        p = table.index.to_numpy(float)
        per_lat = {lat: _largest_safe(p, table[lat].to_numpy(float), ref_load) for lat in table.columns}
        lat0 = [lat for lat in per_lat if np.isclose(lat, 0.0)][0]
        finite = {lat: v for lat, (v, _) in per_lat.items() if np.isfinite(v)}
        if finite:
            top = max(finite.values())
            best = min((lat for lat, v in finite.items() if np.isclose(v, top)), key=abs)
        else:
            best = float("nan")
        rows.append({
            "motion": motion, "angle_deg": angle, "mode": mode,
            "x_used": float(sub["x"].mean()), "anatomical_R_N": ref_load,
            "min_grid_R_N": float(table.to_numpy().min()), "max_grid_R_N": float(table.to_numpy().max()),
            "largest_prolongation_lat0_mm": per_lat[lat0][0], "note_lat0": per_lat[lat0][1],
            "best_lateral_mm": best,
            "largest_prolongation_best_mm": per_lat[best][0] if np.isfinite(best) else float("nan"),
            "note_best": per_lat[best][1] if np.isfinite(best) else "no safe grid point",
            "safe_fraction": float((table.to_numpy() <= ref_load).mean()),
            "not_converged": int((~sub["converged"].astype(bool)).sum()),
            "reserve_flagged": int(sub["reserve_flag"].astype(bool).sum()) if "reserve_flag" in sub else 0,
            "cor_medial_mm": float(sub["cor_medial_mm"].iat[0]) if "cor_medial_mm" in sub else float("nan"),
            "cor_inferior_mm": float(sub["cor_inferior_mm"].iat[0]) if "cor_inferior_mm" in sub else float("nan"),
            "parameter_source": sub["parameter_source"].iat[0] if "parameter_source" in sub else "",
        })
    return pd.DataFrame(rows)


# --------------------------------------------------------------------------- comparisons
LOAD_COLS = ["R_N", "Rx_N", "Ry_N", "Rz_N"]


def compare_loads(before: pd.DataFrame, after: pd.DataFrame, motion: str, state: str) -> pd.DataFrame:
    """One trial and mode, before (anatomical) vs after (``state``), merged on the grid value x."""
    keep = ["x", "shoulder_elv_deg", "arm_elevation_deg", "cor_displacement_mm", *LOAD_COLS, "converged"]
    keep += [c for c in ("reserve_flag",) if c in before and c in after]
    b = before[keep].rename(columns={c: f"{c}_before" for c in keep if c != "x"})
    a = after[keep].rename(columns={c: f"{c}_after" for c in keep if c != "x"})
    m = b.merge(a, on="x", how="outer").sort_values("x")
    for c in LOAD_COLS:
        m[f"{c}_change"] = m[f"{c}_after"] - m[f"{c}_before"]
    m["R_ratio"] = m["R_N_after"] / m["R_N_before"]
    m.insert(0, "state", state)
    m.insert(0, "mode", before["mode"].iat[0])
    m.insert(0, "trial", before["trial"].iat[0])
    m.insert(0, "motion", motion)
    return m.reset_index(drop=True)


def comparison_summary(comp: pd.DataFrame, angles, tolerance: float,
                       angle_motions=(ABDUCTION, FLEXION)) -> pd.DataFrame:
    """Per state, motion, mode: the peak and mean load over the motion, and for the motions in
    ``angle_motions`` the load before/after at the given angles (nearest frame within
    ``tolerance``, config surgery.safe_zone.angle_tolerance_deg; shrug's x axis is a displacement,
    not an angle)."""
    rows = []
    for (state, motion, trial, mode), sub in comp.groupby(["state", "motion", "trial", "mode"], sort=False):
        both = sub.dropna(subset=["R_N_before", "R_N_after"])
        base = {"state": state, "motion": motion, "trial": trial, "mode": mode}
        at = angles if motion in angle_motions else []
        points = [("peak", None), ("mean", None)] + [(f"x={fmt(a)}", a) for a in at]
        for label, a in points:
            if label == "peak":
                rb, ra, xb = both["R_N_before"].max(), both["R_N_after"].max(), np.nan
            elif label == "mean":
                rb, ra, xb = both["R_N_before"].mean(), both["R_N_after"].mean(), np.nan
            else:
                if both.empty:
                    continue
                i = (both["x"] - a).abs().idxmin()
                if abs(both.loc[i, "x"] - a) > tolerance:
                    continue
                rb, ra, xb = both.loc[i, "R_N_before"], both.loc[i, "R_N_after"], both.loc[i, "x"]
            rows.append({**base, "at": label, "x": xb, "R_before_N": rb, "R_after_N": ra,
                         "change_N": ra - rb, "change_pct": 100.0 * (ra - rb) / rb if rb else np.nan})
    return pd.DataFrame(rows)
