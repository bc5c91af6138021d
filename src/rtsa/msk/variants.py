"""The three largest disagreements with the thesis, solved again under the settings the project
already has, one changed at a time (docs/msk.md, "Variants of the settings").

The disagreements (the joint-load and RTSA chapters' comparison rows):

* the reference model's load at 90 deg of abduction (thesis ~800 N): the frame nearest 90 deg of
  the elevation angle, mean over the abduction trials;
* flexion against abduction (thesis: flexion's load double abduction's): the ratio of the largest
  peak over the flexion trials to the largest over the abduction trials;
* the RTSA state in flexion (thesis: significantly higher load): the change of the mean load over
  the raising phase of one flexion trial, RTSA state against anatomical, on the frames both have.

Each variant changes one setting from the run's configuration: ``muscle_parameters`` (table |
table_scaled | model), a solver key (``solver.reserve_optimal_force_Nm``, ``solver.reserve_weight``,
``solver.activation_min``, ``solver.activation_max``) or ``x_axis`` (the elevation angle the load
"at 90 deg" is read on: arm_elevation, the thesis's, or shoulder_elv, the model's glenohumeral
coordinate; the frames and peaks are those of the run's grid). The values are what the solver gives
under that setting: nothing is fitted, and a variant that moves a value away from the thesis is
reported as such. The reserve-dominated rule of the comparisons (``msk.published``) is applied the
same way: such frames are left out of the value at 90 deg and the peaks, and counted.
"""

from __future__ import annotations

import copy
import time
from collections.abc import Mapping

import numpy as np
import pandas as pd

from rtsa.msk.published import reserve_dominated
from rtsa.msk.stage import solve_load
from rtsa.msk.vocabulary import ABDUCTION, ACTIVE, FLEXION, MODEL_NAMES

#: the thesis's values of the three disagreements (discussion and 5.3-5.5)
THESIS_AT90_N = 800.0
THESIS_RATIO = 2.0
#: the settings a variant may change (config msk.<key>), and the values each takes
SOLVER_KEYS = ("solver.reserve_optimal_force_Nm", "solver.reserve_weight", "solver.activation_min",
               "solver.activation_max")
ANGLE_COLUMNS = {"arm_elevation": "arm_elevation_deg", "shoulder_elv": "shoulder_elv_deg"}
DEFAULT = "default"
THESIS = "thesis"


def setting_text(key: str, value) -> str:
    return f"msk.{key} = {value:g}" if isinstance(value, (int, float)) else f"msk.{key} = {value}"


def check_settings(settings: Mapping) -> None:
    """Refuse a variant whose key is not one the analysis can change (ValueError naming it)."""
    for name, s in settings.items():
        key, value = s["key"], s["value"]
        if key == "muscle_parameters":
            from rtsa.msk.stage import MUSCLE_PARAMETER_SOURCES

            if value not in MUSCLE_PARAMETER_SOURCES:
                raise ValueError(f"variant {name}: muscle_parameters {value!r} is not one of {MUSCLE_PARAMETER_SOURCES}")
        elif key == "x_axis":
            if value not in ANGLE_COLUMNS:
                raise ValueError(f"variant {name}: x_axis {value!r} is not one of {sorted(ANGLE_COLUMNS)}")
        elif key not in SOLVER_KEYS:
            raise ValueError(f"variant {name}: {key!r} is not a setting the variants change "
                             f"(muscle_parameters, x_axis, {', '.join(SOLVER_KEYS)})")


def _at(table: pd.DataFrame, column: str, angle: float, tolerance: float) -> float:
    """R_N at the frame nearest ``angle`` of ``column``, NaN when none is within ``tolerance``."""
    e = table[column].to_numpy(float)
    if not e.size:
        return float("nan")
    i = int(np.argmin(np.abs(e - angle)))
    return float(table["R_N"].iat[i]) if abs(e[i] - angle) <= tolerance else float("nan")


def _mean_change_pct(before: pd.DataFrame, after: pd.DataFrame) -> float:
    """The change of the mean load, after against before, on the grid values x both have (as the
    RTSA chapter's comparison: rtsa.surgery.loads.comparison_summary)."""
    m = before[["x", "R_N"]].merge(after[["x", "R_N"]], on="x", suffixes=("_before", "_after")).dropna()
    rb, ra = m["R_N_before"].mean(), m["R_N_after"].mean()
    return float(100.0 * (ra - rb) / rb) if len(m) and rb else float("nan")


class _Solver:
    """Active load tables of the reference model per (muscle parameters, solver settings, geometry),
    each solved once (the default and an x-axis variant share theirs)."""

    def __init__(self, geometries, tab9_by_source, tab10, model, constants, solver_cfg, equilibrium_coordinates,
                 arm_bodies):
        self.geometries, self.tab9, self.tab10 = geometries, tab9_by_source, tab10
        self.model, self.constants, self.solver_cfg = model, constants, solver_cfg
        self.coords, self.arm = list(equilibrium_coordinates), list(arm_bodies)
        self.cache, self.cpu = {}, {}

    def tables(self, source: str, solver_cfg: Mapping) -> dict:
        key = (source, tuple(sorted(solver_cfg.items())))
        if key not in self.cache:
            start = time.process_time()
            self.cache[key] = {k: solve_load(g, self.tab9[source], self.tab10, self.model, self.constants,
                                             dict(solver_cfg), self.coords, self.arm, modes=(ACTIVE,))[ACTIVE].table
                               for k, g in self.geometries.items()}
            self.cpu[key] = time.process_time() - start
        return self.cache[key]


def variant_row(tables: dict, *, trials: Mapping[str, str], pair, angle_column: str, tolerance: float,
                dominated_fraction: float | None) -> dict:
    """The three quantities from one variant's load tables (keyed (state, trial)): ``trials`` the
    anatomical trials by motion, ``pair`` (state, trial) of the RTSA comparison or None."""
    abd = [t for t, m in trials.items() if m == ABDUCTION]
    flx = [t for t, m in trials.items() if m == FLEXION]
    kept, dominated = {}, 0
    for t in abd + flx:
        tab = tables[("anatomical", t)]
        out = reserve_dominated(tab, dominated_fraction)
        kept[t], dominated = tab[~out], dominated + int(out.sum())
    at90 = [_at(kept[t], angle_column, 90.0, tolerance) for t in abd]
    at90 = [v for v in at90 if np.isfinite(v)]
    peak = {t: float(kept[t]["R_N"].max()) if len(kept[t]) else float("nan") for t in abd + flx}
    p_abd = max((peak[t] for t in abd), default=float("nan"))
    p_flx = max((peak[t] for t in flx), default=float("nan"))
    change = float("nan")
    if pair is not None and ("anatomical", pair[1]) in tables and tuple(pair) in tables:
        change = _mean_change_pct(tables[("anatomical", pair[1])], tables[tuple(pair)])
    solved = [tables[k] for k in tables]
    return {"abduction_90_N": float(np.mean(at90)) if at90 else float("nan"), "abduction_90_trials": len(at90),
            "abduction_peak_N": p_abd, "flexion_peak_N": p_flx, "flexion_over_abduction": p_flx / p_abd,
            "rtsa_flexion_change_pct": change, "frames": int(sum(len(t) for t in solved)),
            "not_converged": int(sum((~t["converged"].astype(bool)).sum() for t in solved)),
            "reserve_dominated": dominated,
            "max_reserve_fraction": float(max(t["reserve_fraction"].max() for t in solved))}


def solve_variants(geometries: Mapping, tab9_by_source: Mapping[str, pd.DataFrame], tab10: pd.DataFrame, *,
             msk: Mapping, settings: Mapping, pair=None) -> pd.DataFrame:
    """One row per variant (the thesis's values first, then the run's settings, then each of
    ``settings``, name -> {key, value}, one setting changed): the three quantities, the frames
    solved, not converged and reserve-dominated, the CPU time of its solves and the sentence.
    ``geometries``: (state, trial) -> Geometry, the anatomical abduction and flexion trials of
    ``msk["trials"]`` and, with ``pair`` = (state, trial), that RTSA state's trial;
    ``tab9_by_source``: Tab. 9 per muscle-parameter source used; ``msk``: the msk config."""
    check_settings(settings)
    trials = {t: m for t, m in msk["trials"].items() if m in (ABDUCTION, FLEXION) and ("anatomical", t) in geometries}
    model = msk["reference_model"]
    published = msk["published"]
    solver = _Solver(geometries, tab9_by_source, tab10, model, msk["muscle_models"], msk["solver"],
                     msk["equilibrium_coordinates"], msk["arm_bodies"])
    run_axis = {m: msk["x_axis"][m] for m in (ABDUCTION, FLEXION)}
    rows = []
    cases = [(DEFAULT, None, None)] + [(n, s["key"], s["value"]) for n, s in settings.items()]
    for name, key, value in cases:
        source, cfg, axis = msk["muscle_parameters"], copy.deepcopy(dict(msk["solver"])), run_axis[ABDUCTION]
        if key == "muscle_parameters":
            source = value
        elif key == "x_axis":
            axis = value
        elif key is not None:
            cfg[key.split(".", 1)[1]] = value
        axis = axis if axis in ANGLE_COLUMNS else "arm_elevation"
        cpu_before = dict(solver.cpu)
        tables = solver.tables(source, cfg)
        cpu = sum(v for k, v in solver.cpu.items() if k not in cpu_before)
        row = variant_row(tables, trials=trials, pair=pair, angle_column=ANGLE_COLUMNS[axis],
                          tolerance=published["angle_tolerance_deg"],
                          dominated_fraction=published.get("reserve_dominated_fraction"))
        rows.append({"variant": name, "setting": "the run's settings" if key is None else setting_text(key, value),
                     "muscle_parameters": source, "angle": axis, **row, "cpu_s": cpu})
    out = pd.DataFrame(rows)
    abd = ", ".join(t for t, m in trials.items() if m == ABDUCTION)
    flx = ", ".join(t for t, m in trials.items() if m == FLEXION)
    out["basis"] = (f"{MODEL_NAMES.get(model, model)}, active; at 90 deg: R_N at the frame nearest 90 deg of the "
                    f"row's angle (within +-{published['angle_tolerance_deg']:g} deg), mean over {abd}; peaks: largest "
                    f"R_N over {flx} / over {abd}"
                    + (f"; RTSA: mean R_N over the frames of {pair[1]} both states have, {pair[0]} against anatomical"
                       if pair else "; RTSA: not solved (no RTSA state in this run)")
                    + ("" if published.get("reserve_dominated_fraction") is None else
                       f"; frames whose reserve torque exceeds {100 * published['reserve_dominated_fraction']:g} % of "
                       "the gravity torque left out of the value at 90 deg and the peaks"))
    thesis = {c: np.nan for c in out.columns}
    thesis.update({"variant": THESIS, "setting": "the thesis (discussion, 5.3-5.5)", "muscle_parameters": "",
                   "angle": "", "basis": "published values", "abduction_90_N": THESIS_AT90_N,
                   "flexion_over_abduction": THESIS_RATIO})
    out = pd.concat([pd.DataFrame([thesis]), out], ignore_index=True)
    out["sentence"] = sentences(out, published)
    for c in ("abduction_90_trials", "frames", "not_converged", "reserve_dominated"):
        out[c] = out[c].astype("Int64")
    return out


def _n(v: float, spec: str) -> str:
    """``v`` formatted by ``spec`` ("{:.0f} N"), "NA" for a missing value."""
    return spec.format(v) if v is not None and np.isfinite(v) else "NA"


def _pct(v: float, ref: float) -> str:
    return f"{100 * v / ref:.0f} %" if np.isfinite(v) and ref else "NA"


def sentences(table: pd.DataFrame, published: Mapping) -> list[str]:
    """One sentence per row from its numbers: what the variant gives beside the run's settings
    and the thesis; the default row says which variant moved each quantity most and whether any
    came within the comparisons' ``approx_rel`` of the thesis."""
    d = table[table["variant"] == DEFAULT].iloc[0]
    rel, negl = published["approx_rel"], published["negligible_pct"]
    out = []
    for r in table.itertuples():
        if r.variant == THESIS:
            out.append(f"The thesis reports about {r.abduction_90_N:.0f} N at 90 deg of abduction (Thelen 2003), a "
                       f"flexion load {r.flexion_over_abduction:g} times abduction's and a significantly higher load "
                       f"after RTSA in flexion (read as a rise of the mean load above {negl:g} %).")
            continue
        parts = (f"{_n(r.abduction_90_N, '{:.0f} N')} at 90 deg of abduction ({_pct(r.abduction_90_N, THESIS_AT90_N)} "
                 f"of the thesis's {THESIS_AT90_N:.0f} N, {int(r.abduction_90_trials)} trials), flexion / abduction "
                 f"{_n(r.flexion_over_abduction, '{:.2f}')}, RTSA in flexion "
                 + (f"{r.rtsa_flexion_change_pct:+.1f} %" if np.isfinite(r.rtsa_flexion_change_pct) else "NA"))
        extra = []
        if r.not_converged:
            extra.append(f"{int(r.not_converged)} of {int(r.frames)} frames not converged")
        if r.reserve_dominated:
            extra.append(f"{int(r.reserve_dominated)} reserve-dominated frames left out")
        tail = f" ({'; '.join(extra)})" if extra else ""
        if r.variant == DEFAULT:
            out.append(f"With the run's settings the reference model gives {parts}{tail}. " + _summary(table, rel, negl))
        else:
            out.append(f"With {r.setting} (everything else as run): {parts}{tail}; the run's settings give "
                       f"{_n(d.abduction_90_N, '{:.0f} N')}, {_n(d.flexion_over_abduction, '{:.2f}')} and "
                       + (f"{d.rtsa_flexion_change_pct:+.1f} %." if np.isfinite(d.rtsa_flexion_change_pct) else "NA."))
    return out


def _summary(table: pd.DataFrame, rel: float, negl: float) -> str:
    d = table[table["variant"] == DEFAULT].iloc[0]
    v = table[~table["variant"].isin([DEFAULT, THESIS])]
    if v.empty:
        return "No variant was configured."
    words = []
    for col, target, what, fmt in (("abduction_90_N", THESIS_AT90_N, "the load at 90 deg of abduction", "{:.0f} N"),
                                   ("flexion_over_abduction", THESIS_RATIO, "flexion / abduction", "{:.2f}")):
        vals = v[col].astype(float)
        if not vals.notna().any():
            continue
        best = v.loc[(vals - target).abs().idxmin()]
        near = (vals - target).abs() <= rel * target
        words.append(f"{what} comes closest to the thesis with {best.setting} ({_n(best[col], fmt)}, run "
                     f"{_n(d[col], fmt)}, thesis {fmt.format(target)}); "
                     + (f"{int(near.sum())} variant(s) within {100 * rel:g} % of it" if near.any()
                        else f"no variant comes within {100 * rel:g} % of it"))
    ch = v["rtsa_flexion_change_pct"].astype(float)
    if ch.notna().any():
        best = v.loc[ch.idxmax()]
        rises = int((ch > negl).sum())
        words.append(f"the RTSA change in flexion is largest with {best.setting} ({best.rtsa_flexion_change_pct:+.1f} %, "
                     f"run {d.rtsa_flexion_change_pct:+.1f} %); "
                     + (f"{rises} variant(s) give a rise above {negl:g} %" if rises
                        else f"no variant gives a rise above {negl:g} %"))
    return "Of the variants, " + "; ".join(words) + "."
