"""The patients stage's tables (docs/patients.md): each shoulder's load against the anatomical
one at every safe-zone posture (inside or outside the zone), the cohort-mean grid interpolated at
the shoulder's prolongation beside its exact solve, and a summary per posture.

The safe zone's rule is the surgery stage's (rtsa.surgery.loads.safe_zone): a load at or below
the anatomical load of the same posture and mode (no margin) is inside."""

from __future__ import annotations

import numpy as np
import pandas as pd

from rtsa.errors import InputDataError
from rtsa.patients import targets
from rtsa.patients.solve import PARAMETERS

POSTURE = ["motion", "angle_deg", "mode"]


def _reference(grid: pd.DataFrame) -> pd.DataFrame:
    """The anatomical load per posture (the grid's reference rows)."""
    ref = grid[grid["kind"] == "grid_reference"]
    if ref.empty:
        raise InputDataError(targets.GRID_LOAD, "no anatomical reference rows (kind grid_reference)")
    return (ref.groupby(POSTURE, sort=True)
            .agg(anatomical_R_N=("R_N", "mean"), anatomical_reserve_flag=("reserve_flag", "any")).reset_index())


def loads_table(shoulders: list[pd.DataFrame], grid: pd.DataFrame, cohort: pd.DataFrame, body_mass_kg: float,
                intervals: pd.DataFrame | None = None) -> pd.DataFrame:
    """One row per shoulder of the cohort and posture (``targets.LOADS``). ``shoulders``: the
    per-shoulder load tables; only shoulders of ``cohort`` (the geometry stage's cohort table,
    exclusions applied) are kept. ``intervals``: per shoulder and posture ``R_lo_N``, ``R_hi_N``
    and ``interval`` (how it was propagated), or None (not built: blank)."""
    from rtsa.msk import percent_body_weight

    parts = [s for s in shoulders if len(s)]
    if not parts:
        return pd.DataFrame(columns=targets.LOADS.columns)
    own = pd.concat(parts, ignore_index=True)
    own = own[own["shoulder_id"].isin(set(cohort["shoulder_id"]))]
    ids = cohort.set_index("shoulder_id")["patient_id"]
    out = own.merge(_reference(grid), on=POSTURE, how="left")
    if out["anatomical_R_N"].isna().any():
        miss = out.loc[out["anatomical_R_N"].isna(), POSTURE].drop_duplicates().to_dict("records")
        raise InputDataError(targets.GRID_LOAD, f"no anatomical reference for {miss}")
    out["patient_id"] = out["shoulder_id"].map(ids)
    out["R_pct_bw"] = percent_body_weight(out["R_N"], body_mass_kg)
    out["ratio"] = out["R_N"] / out["anatomical_R_N"]
    out["change_pct"] = 100.0 * (out["ratio"] - 1.0)
    out["inside"] = out["R_N"] <= out["anatomical_R_N"]
    if intervals is not None and len(intervals):
        out = out.merge(intervals[["shoulder_id", *POSTURE, "R_lo_N", "R_hi_N", "interval"]],
                        on=["shoulder_id", *POSTURE], how="left")
        out["interval"] = out["interval"].fillna("not built")
    else:
        out["R_lo_N"], out["R_hi_N"], out["interval"] = np.nan, np.nan, "not built"
    out["converged"] = out["converged"].astype(bool)
    out["reserve_flag"] = out["reserve_flag"].astype(bool)
    out["anatomical_reserve_flag"] = out["anatomical_reserve_flag"].astype(bool)
    out = out.sort_values(["shoulder_id", "motion", "angle_deg", "mode"]).reset_index(drop=True)
    return out[targets.LOADS.columns]


def grid_interpolator(grid: pd.DataFrame, motion: str, angle: float, mode: str):
    """Bilinear interpolation of the grid's load over (prolongation, lateralisation) at one
    posture: a function (axial, lateral) -> R_N, NaN outside the grid."""
    from scipy.interpolate import RegularGridInterpolator

    g = grid[(grid["kind"] == "grid") & (grid["motion"] == motion) & (grid["angle_deg"] == angle)
             & (grid["mode"] == mode)]
    if g.empty:
        raise InputDataError(targets.GRID_LOAD, f"no grid rows for {motion} {angle:g} {mode}")
    table = g.groupby(["prolongation_axial_mm", "prolongation_lateral_mm"])["R_N"].mean().unstack(1).sort_index()
    table = table[sorted(table.columns)]
    if table.isna().any().any():
        raise InputDataError(targets.GRID_LOAD, f"the grid of {motion} {angle:g} {mode} is not complete")
    f = RegularGridInterpolator((table.index.to_numpy(float), table.columns.to_numpy(float)), table.to_numpy(float),
                                method="linear", bounds_error=False, fill_value=np.nan)
    return lambda axial, lateral: float(f([[axial, lateral]])[0])


def exact_vs_grid(loads: pd.DataFrame, grid: pd.DataFrame) -> pd.DataFrame:
    """Per shoulder and posture: the grid (at the cohort-mean COR shift) interpolated at the
    shoulder's prolongation and lateralisation beside its exact load (``targets.EXACT_VS_GRID``).
    ``difference_pct``: grid minus exact in percent of the posture's anatomical load (the safe
    zone's boundary; a passive load near zero would make a percentage of the exact load
    meaningless); NaN (``in_grid`` False) where the shoulder lies outside the grid."""
    cor = grid[grid["kind"] == "grid"][["cor_medial_mm", "cor_inferior_mm"]].iloc[0]
    rows = []
    for (motion, angle, mode), sub in loads.groupby(POSTURE, sort=True):
        f = grid_interpolator(grid, motion, angle, mode)
        for r in sub.itertuples(index=False):
            g = f(r.prolongation_axial_mm, r.prolongation_lateral_mm)
            rows.append({
                "shoulder_id": r.shoulder_id, **{p: getattr(r, p) for p in PARAMETERS},
                "cor_medial_offset_mm": r.cor_medial_mm - float(cor["cor_medial_mm"]),
                "cor_inferior_offset_mm": r.cor_inferior_mm - float(cor["cor_inferior_mm"]),
                "motion": motion, "angle_deg": angle, "mode": mode, "anatomical_R_N": r.anatomical_R_N,
                "exact_R_N": r.R_N, "grid_R_N": g, "difference_N": g - r.R_N,
                "difference_pct": 100.0 * (g - r.R_N) / r.anatomical_R_N,
                "in_grid": bool(np.isfinite(g)), "exact_inside": bool(r.inside),
                "grid_inside": bool(np.isfinite(g) and g <= r.anatomical_R_N),
                "same_side": bool(np.isfinite(g) and (g <= r.anatomical_R_N) == bool(r.inside)),
            })
    out = pd.DataFrame(rows, columns=targets.EXACT_VS_GRID.columns)
    return out.sort_values(["shoulder_id", *POSTURE]).reset_index(drop=True)


def summary_table(loads: pd.DataFrame, comparison: pd.DataFrame) -> pd.DataFrame:
    """Per posture: shoulders, how many lie outside the safe zone, the ratios, reserve flags, and
    the grid shortcut's error (``targets.SUMMARY``)."""
    rows = []
    for key, sub in loads.groupby(POSTURE, sort=True):
        c = comparison.set_index(POSTURE).loc[[key]] if len(comparison) else comparison
        ing = c[c["in_grid"]]
        rows.append({
            **dict(zip(POSTURE, key)), "n_shoulders": int(sub["shoulder_id"].nunique()),
            "n_outside": int((~sub["inside"]).sum()), "median_ratio": float(sub["ratio"].median()),
            "max_ratio": float(sub["ratio"].max()), "n_reserve_flagged": int(sub["reserve_flag"].sum()),
            "n_in_grid": int(len(ing)),
            "median_abs_difference_pct": float(ing["difference_pct"].abs().median()) if len(ing) else np.nan,
            "max_abs_difference_pct": float(ing["difference_pct"].abs().max()) if len(ing) else np.nan,
            "n_side_disagree": int((~ing["same_side"]).sum()),
        })
    return pd.DataFrame(rows, columns=targets.SUMMARY.columns)


def shortcut_sentence(summary: pd.DataFrame, mode: str = "active") -> str:
    """The exact-vs-grid conclusion, from the summary table: how far the cohort-mean grid is from
    each shoulder's exact load, and at which postures it puts a shoulder on the wrong side."""
    s = summary[summary["mode"] == mode]
    if s.empty or not s["n_in_grid"].sum():
        return "No shoulder lies within the safe-zone grid; the grid was not compared."
    worst = s.loc[s["max_abs_difference_pct"].idxmax()]
    wrong = s[s["n_side_disagree"] > 0]
    n_wrong, n_all = int(s["n_side_disagree"].sum()), int(s["n_in_grid"].sum())
    text = (f"Interpolated at each shoulder's own prolongation and lateralisation, the safe-zone grid (computed at "
            f"the cohort-mean COR shift) differs from the exact {mode} load by a median of "
            f"{s['median_abs_difference_pct'].median():.1f} % of the anatomical load (largest difference "
            f"{worst['max_abs_difference_pct']:.1f} %, {worst['motion']} at "
            f"{worst['angle_deg']:g} deg)")
    if n_wrong == 0:
        return text + f"; it puts every one of the {n_all} shoulder-postures on the right side of the safe zone."
    where = ", ".join(f"{r.motion} {r.angle_deg:g} deg ({r.n_side_disagree})" for r in wrong.itertuples())
    return (text + f"; it puts {n_wrong} of {n_all} shoulder-postures on the wrong side of the safe zone "
            f"({where}): for those shoulders the cohort-mean grid is not good enough, their own COR shift decides.")
