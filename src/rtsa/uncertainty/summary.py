"""The cohort's uncertainty: per-shoulder intervals in one table, the cohort t-tests across the
draws, and (demo only, the caller passes the truth) the coverage of the intervals.

* :func:`cohort_table` - results/geometry/cohort.tsv + ``<component>_lo`` / ``_hi`` (the
  percentile interval of the draws) and ``<component>_sd``, with the draws used per shoulder;
* :func:`interval_summary` - per component the widths, the noise and the cost;
* :func:`draw_cohorts` - draw d of every shoulder as one cohort (the default values replaced);
* :func:`draw_statistics` - each configured Welch t-test of the outcome (config cohort.ttests)
  on every draw's cohort: the fraction of draws significant at alpha, the median and the
  spread of the p values, beside the default cohort's p;
* :func:`coverage_table` - per component the fraction of shoulders whose interval holds the
  true value, with its Clopper-Pearson interval, for the percentile interval and for the
  normal one (default +- z SD).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import stats as sps

from rtsa.errors import InputDataError
from rtsa.stats.inference import welch_ttest


def cohort_table(cohort: pd.DataFrame, results: dict[str, dict], components) -> pd.DataFrame:
    """The geometry cohort with each component's interval (lo, hi) and SD over the draws.
    ``results``: shoulder_id -> uncertainty.json; a cohort shoulder without one is an error."""
    out = cohort.copy()
    missing = sorted(set(out["shoulder_id"].astype(str)) - set(results))
    if missing:
        raise InputDataError(None, f"no uncertainty result for cohort shoulder(s) {', '.join(missing)}")
    ids = out["shoulder_id"].astype(str)
    for c in components:
        for k in ("lo", "hi", "sd"):
            out[f"{c}_{k}"] = [results[i].get("intervals", {}).get(c, {}).get(k, np.nan) for i in ids]
    out["draws_usable"] = [results[i].get("draws_usable", 0) for i in ids]
    return out


def interval_summary(table: pd.DataFrame, results: dict[str, dict], components) -> pd.DataFrame:
    """Per component over the cohort: shoulders, draws used, the noise the draws used, the median
    and largest interval width and the mean SD [mm], the warm start's largest distance from the
    default solution [mm] and the median CPU seconds of one draw."""
    res = [results[str(i)] for i in table["shoulder_id"]]
    ws = [r["warm_start"]["max_output_diff_mm"] for r in res if r.get("warm_start")]
    cpu = [r["cpu_s_per_draw"] for r in res if r.get("cpu_s_per_draw") is not None]
    rows = []
    for c in components:
        w = (table[f"{c}_hi"] - table[f"{c}_lo"]).to_numpy(float)
        rows.append({"component": c, "n_shoulders": int(np.isfinite(w).sum()),
                     "draws_usable_median": float(table["draws_usable"].median()),
                     "contour_noise_mm": res[0]["noise"]["contour_mm"] if res else np.nan,
                     "edge_noise_mm": res[0]["noise"]["edge_mm"] if res else np.nan,
                     "median_width_mm": float(np.nanmedian(w)), "max_width_mm": float(np.nanmax(w)),
                     "mean_sd_mm": float(table[f"{c}_sd"].mean()),
                     "warm_start_max_diff_mm": float(max(ws)) if ws else np.nan,
                     "cpu_s_per_draw_median": float(np.median(cpu)) if cpu else np.nan})
    return pd.DataFrame(rows)


def draw_cohorts(cohort: pd.DataFrame, results: dict[str, dict], components) -> dict[int, pd.DataFrame]:
    """draw number -> the cohort with every shoulder's components of that draw (NaN where the
    shoulder's draw failed or did not converge)."""
    ids = cohort["shoulder_id"].astype(str).tolist()
    n = max((len(results[i].get("draws", [])) for i in ids), default=0)
    out = {}
    for d in range(1, n + 1):
        df = cohort.copy()
        for c in components:
            vals = []
            for i in ids:
                row = next((r for r in results[i].get("draws", []) if r["draw"] == d), None)
                vals.append(row[c] if row and row.get("ok") and row.get("converged") else np.nan)
            df[c] = vals
        out[d] = df
    return out


def _groups(df: pd.DataFrame, spec: dict, outcome: str):
    a_name, b_name = (str(g) for g in spec["groups"])
    col = df[spec["column"]].astype(str)
    return df.loc[col == a_name, outcome].dropna(), df.loc[col == b_name, outcome].dropna()


def draw_statistics(cohort: pd.DataFrame, draws: dict[int, pd.DataFrame], cohort_cfg: dict) -> pd.DataFrame:
    """Each t-test of config cohort.ttests on the outcome, per draw: the fraction of draws with
    p < alpha, the median p and its 2.5 / 97.5 % points, and the same test on the default cohort."""
    outcome, alpha = cohort_cfg["outcome"], cohort_cfg["alpha"]
    rows = []
    for key, spec in cohort_cfg["ttests"].items():
        a, b = _groups(cohort, spec, outcome)
        p0 = welch_ttest(a, b, alpha)["p"] if min(len(a), len(b)) >= 2 else np.nan
        ps, est = [], []
        for df in draws.values():
            a, b = _groups(df, spec, outcome)
            if min(len(a), len(b)) < 2:
                continue
            r = welch_ttest(a, b, alpha)
            ps.append(r["p"])
            est.append(a.mean() - b.mean())
        ps = np.array(ps, float)
        rows.append({"name": f"welch_t_{key}", "groups": "-".join(str(g) for g in spec["groups"]),
                     "variable": outcome, "alpha": alpha, "p_default": p0,
                     "significant_default": bool(p0 < alpha) if np.isfinite(p0) else False,
                     "n_draws": len(ps),
                     "fraction_significant": float(np.mean(ps < alpha)) if len(ps) else np.nan,
                     "median_p": float(np.median(ps)) if len(ps) else np.nan,
                     "p_lo": float(np.quantile(ps, 0.025)) if len(ps) else np.nan,
                     "p_hi": float(np.quantile(ps, 0.975)) if len(ps) else np.nan,
                     "difference_lo": float(np.quantile(est, 0.025)) if est else np.nan,
                     "difference_hi": float(np.quantile(est, 0.975)) if est else np.nan})
    return pd.DataFrame(rows)


def binomial_ci(k: int, n: int, level: float) -> tuple[float, float]:
    """Clopper-Pearson interval of a proportion k / n."""
    if n == 0:
        return float("nan"), float("nan")
    ci = sps.binomtest(int(k), int(n)).proportion_ci(confidence_level=level, method="exact")
    return float(ci.low), float(ci.high)


def coverage_table(cohort: pd.DataFrame, truth: pd.DataFrame, components, level: float) -> pd.DataFrame:
    """Per component and interval kind: shoulders, how many intervals hold the true value, the
    fraction with its Clopper-Pearson interval (at ``level``), whether the nominal level lies in
    it, the mean width and the mean |default - true| [mm]."""
    t = truth.assign(shoulder_id=truth["shoulder_id"].astype(str)).set_index("shoulder_id")
    df = cohort[cohort["shoulder_id"].astype(str).isin(t.index)].copy()
    z = float(sps.norm.ppf(0.5 + level / 2.0))
    rows = []
    for c in components:
        true = t.loc[df["shoulder_id"].astype(str), c].to_numpy(float)
        est = df[c].to_numpy(float)
        for kind, lo, hi in (("percentile", df[f"{c}_lo"].to_numpy(float), df[f"{c}_hi"].to_numpy(float)),
                             ("normal", est - z * df[f"{c}_sd"].to_numpy(float), est + z * df[f"{c}_sd"].to_numpy(float))):
            ok = np.isfinite(lo) & np.isfinite(hi)
            inside = (true >= lo) & (true <= hi) & ok
            n, k = int(ok.sum()), int(inside.sum())
            ci_lo, ci_hi = binomial_ci(k, n, level)
            rows.append({"component": c, "interval": kind, "nominal": level, "n_shoulders": n, "covered": k,
                         "coverage": k / n if n else np.nan, "ci_low": ci_lo, "ci_high": ci_hi,
                         "nominal_in_ci": bool(ci_lo <= level <= ci_hi) if n else False,
                         "mean_width_mm": float(np.mean((hi - lo)[ok])) if n else np.nan,
                         "mean_abs_error_mm": float(np.mean(np.abs(est - true)[ok])) if n else np.nan,
                         "rms_error_mm": float(np.sqrt(np.mean(((est - true)[ok]) ** 2))) if n else np.nan,
                         "mean_sd_mm": float(np.mean(df[f"{c}_sd"].to_numpy(float)[ok])) if n else np.nan})
    return pd.DataFrame(rows)


__all__ = ["cohort_table", "interval_summary", "draw_cohorts", "draw_statistics", "coverage_table", "binomial_ci"]
