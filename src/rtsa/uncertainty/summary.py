"""The cohort's uncertainty: per-shoulder intervals in one table, the cohort t-tests across the
draws, and (demo only, the caller passes the truth) the coverage of the intervals.

* :func:`method_error_table` - the method's own error per component, from the verification
  stage's virtual surgeries (their truth is constructed by the method: zero displacement), not
  from any ground truth (switch ``uncertainty.method_error``);
* :func:`cohort_table` - results/geometry/cohort.tsv + the interval columns
  (:func:`interval_columns`): ``<component>_lo`` / ``_hi`` (the reported interval), ``_sd`` (the
  draws' SD), ``_annotation_lo`` / ``_annotation_hi`` (the percentile interval of the draws),
  ``_method_sd`` (the method term, 0 when switched off), ``_nu_eff`` / ``_k`` (the effective
  degrees of freedom and the coverage factor of the reported interval), with the draws used per
  shoulder;
* :func:`welch_satterthwaite`, :func:`coverage_factor` - the GUM's (JCGM 100:2008, G.4) effective
  degrees of freedom of a combined standard uncertainty and its coverage factor;
* :func:`interval_summary` - per component the widths, the noise and the cost;
* :func:`draw_cohorts` - draw d of every shoulder as one cohort (the default values replaced);
* :func:`draw_statistics` - each configured Welch t-test of the outcome (config cohort.ttests)
  on every draw's cohort: the fraction of draws significant at alpha, the median and the
  spread of the p values, beside the default cohort's p;
* :func:`coverage_table` - per component the fraction of shoulders whose interval holds the
  true value, with its Clopper-Pearson interval, for the percentile interval, the normal one
  (default +- k SD of the draws) and, with the method term, the reported one (default +- k
  total SD) and the same with the normal quantile z for comparison;
* :func:`coverage_check` - whether a coverage is consistent with the nominal level.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import stats as sps

from rtsa.errors import InputDataError
from rtsa.stats import welch_ttest
from rtsa.uncertainty import targets


# the virtual surgery's column (results/verification/virtual_surgery.tsv, expected value 0) whose
# spread stands for each component's method error: the humerus's apparent shift between the two
# films for the COR shift (the same registration of the two films through the clavicle and the
# preoperative head centre), the apparent prolongation for the prolongation (docs/uncertainty.md)
METHOD_ERROR_SOURCE = {"cor_medial_mm": "medial_shift_mm", "cor_inferior_mm": "inferior_shift_mm",
                       "prolongation_axial_mm": "prolongation_axial_mm",
                       "prolongation_lateral_mm": "prolongation_lateral_mm"}
METHOD_ERROR_KINDS = ("none", "virtual_surgery", "sensitivity")
COVERAGE_FACTORS = ("welch_satterthwaite", "normal")
INTERVAL_SUFFIXES = targets.INTERVAL_SUFFIXES
METHOD_ERROR_COLUMNS = targets.METHOD_ERROR.columns


def welch_satterthwaite(u, nu):
    """Effective degrees of freedom of the combined standard uncertainty u_c = sqrt(sum u_i^2)
    (JCGM 100:2008, G.4.1): nu_eff = u_c^4 / sum(u_i^4 / nu_i). ``u`` and ``nu`` are sequences of
    equal length (numbers or arrays broadcast together, one entry per input quantity). A term with
    u_i = 0 contributes nothing; nu_i = inf is an exactly known term; where every u_i is 0 the
    result is NaN. nu_eff lies between the smallest nu_i and their sum."""
    u = [np.asarray(x, float) for x in u]
    nu = [np.asarray(x, float) for x in nu]
    if len(u) != len(nu):
        raise ValueError(f"welch_satterthwaite: {len(u)} uncertainties but {len(nu)} degrees of freedom")
    uc2 = sum(x ** 2 for x in u)
    with np.errstate(divide="ignore", invalid="ignore"):
        den = sum(np.where(x == 0, 0.0, x ** 4 / n) for x, n in zip(u, nu))
        out = np.where(uc2 > 0, uc2 ** 2 / den, np.nan)
    return float(out) if out.ndim == 0 else out


def coverage_factor(nu_eff, level: float, kind: str):
    """The coverage factor k of an interval value +- k u_c at ``level``: ``welch_satterthwaite``
    the Student t quantile t_((1 + level)/2)(nu_eff) (JCGM 100:2008, G.4.1, G.3; nu_eff = inf is
    the normal quantile), ``normal`` the normal quantile z whatever nu_eff."""
    if kind not in COVERAGE_FACTORS:
        raise ValueError(f"uncertainty.coverage_factor must be one of {', '.join(COVERAGE_FACTORS)}, got {kind!r}")
    q = 0.5 + level / 2.0
    nu = np.asarray(nu_eff, float)
    if kind == "normal":
        out = np.full(nu.shape, float(sps.norm.ppf(q)))
    else:
        with np.errstate(invalid="ignore"):
            out = np.where(np.isinf(nu), sps.norm.ppf(q), sps.t.ppf(q, np.where(nu > 0, nu, np.nan)))
    return float(out) if out.ndim == 0 else out


def interval_columns(components) -> list[str]:
    """The columns :func:`cohort_table` adds to the cohort, in order."""
    return [f"{c}_{k}" for c in components for k in INTERVAL_SUFFIXES] + ["draws_usable"]


def method_error_table(virtual_surgery: pd.DataFrame | None, components, kind: str, path=None) -> pd.DataFrame:
    """Per component the method-error SD [mm] the intervals add to the draws' SD.

    ``kind`` ``none``: 0. ``virtual_surgery``: the root mean square about zero of the virtual
    surgeries' converged patient rows (their expected displacement is zero by construction, so
    the RMS holds the method's bias and its scatter) in the column :data:`METHOD_ERROR_SOURCE`
    names; ``virtual_surgery`` is results/verification/virtual_surgery.tsv.

    Column ``dof``: the degrees of freedom of rms_mm as a standard uncertainty (GUM G.3): an RMS
    about the known expected value zero of n independent virtual surgeries has n (no mean is
    estimated); NaN with ``none`` (no term)."""
    if kind not in METHOD_ERROR_KINDS:
        raise ValueError(f"uncertainty.method_error must be one of {', '.join(METHOD_ERROR_KINDS)}, got {kind!r}")
    if kind == "sensitivity":
        raise ValueError("uncertainty.method_error: sensitivity is sensitivity_method_error's (the analyses' tables)")
    rows = []
    if kind == "virtual_surgery":
        if virtual_surgery is None:
            raise InputDataError(path, "uncertainty.method_error: virtual_surgery needs the virtual-surgery table")
        vs = virtual_surgery
        if "row" in vs.columns:
            vs = vs[vs["row"].astype(str) == "patient"]
        if "converged" in vs.columns:
            vs = vs[vs["converged"].astype(str).str.lower() == "true"]
    for c in components:
        if kind == "none":
            rows.append({"component": c, "source": "none", "n": 0, "mean_mm": np.nan, "rms_mm": 0.0, "dof": np.nan})
            continue
        src = METHOD_ERROR_SOURCE.get(c)
        if src is None or src not in vs.columns:
            raise InputDataError(path, f"no virtual-surgery column for the method error of component {c!r}")
        v = pd.to_numeric(vs[src], errors="coerce").dropna().to_numpy(float)
        if len(v) < 2:
            raise InputDataError(path, f"{len(v)} converged virtual surgery/ies with {src}: the method error of "
                                       f"{c} needs two or more (or set uncertainty.method_error: none)")
        rows.append({"component": c, "source": src, "n": len(v), "mean_mm": float(v.mean()),
                     "rms_mm": float(np.sqrt(np.mean(v ** 2))), "dof": float(len(v))})
    return pd.DataFrame(rows, columns=METHOD_ERROR_COLUMNS)


def sensitivity_method_error(tables: dict[str, pd.DataFrame], components, path=None) -> pd.DataFrame:
    """Per component the method-error SD [mm] from the sensitivity analyses' spread: for each
    analysis (``tables``: name -> results/sensitivity/<name>.tsv, the long table) the mean square
    deviation of each patient's converged grid cells from that patient's default cell (the
    setting the method runs with), summed over the analyses as independent error sources:
    sigma_m = sqrt(sum_a mean_(patients, cells) (x - x_default)^2). The analyses to use are
    settings the method could equally have run with (the view grid, the mesh density; config
    uncertainty.method_error_analyses), not deliberate perturbations of a fitted value. No ground truth enters.

    Column ``dof``: the cells of one patient's grid are not independent (they share the patient's
    segmentation, and the deviation changes smoothly along the grid), so each analysis's mean
    square counts one degree of freedom per patient with a converged cell beside its default (the
    lower bound; the number of cells would be the upper one), and the analyses' mean squares are
    combined by Welch-Satterthwaite: dof = (sum_a ms_a)^2 / sum_a(ms_a^2 / patients_a)."""
    rows = []
    for c in components:
        total, n, parts, ms_parts, nu_parts = 0.0, 0, [], [], []
        for name, t in tables.items():
            if c not in t.columns:
                raise InputDataError(path, f"sensitivity table {name!r} has no column {c!r}")
            t = t[t["row"].astype(str) == "grid"] if "row" in t.columns else t
            ok = t["converged"].astype(str).str.lower() == "true"
            default = t["is_default"].astype(str).str.lower() == "true"
            dev, patients = [], 0
            for sid, g in t.groupby(t["shoulder_id"].astype(str)):
                d = g[default.loc[g.index] & ok.loc[g.index]]
                if d.empty:
                    continue
                x0 = float(d[c].iloc[0])
                cells = g[~default.loc[g.index] & ok.loc[g.index]]
                got = pd.to_numeric(cells[c], errors="coerce").dropna().to_numpy(float) - x0
                patients += int(len(got) > 0)
                dev.extend(got.tolist())
            if not dev:
                raise InputDataError(path, f"sensitivity analysis {name!r}: no converged cell beside a converged default")
            ms = float(np.mean(np.square(dev)))
            total += ms
            n += len(dev)
            parts.append(f"{name} {np.sqrt(ms):.3f}")
            ms_parts.append(ms)
            nu_parts.append(patients)
        dof = welch_satterthwaite(np.sqrt(ms_parts), nu_parts) if total > 0 else np.nan
        rows.append({"component": c, "source": "sensitivity: " + ", ".join(parts), "n": n, "mean_mm": np.nan,
                     "rms_mm": float(np.sqrt(total)), "dof": float(dof)})
    return pd.DataFrame(rows, columns=METHOD_ERROR_COLUMNS)


def cohort_table(cohort: pd.DataFrame, results: dict[str, dict], components, level: float,
                 method_sd: dict | None = None, method_dof: dict | None = None, *,
                 coverage_factor_kind: str) -> pd.DataFrame:
    """The geometry cohort with each component's interval columns (:func:`interval_columns`).
    ``results``: shoulder_id -> uncertainty.json (a cohort shoulder without one is an error);
    ``method_sd``: component -> method-error SD [mm] (:func:`method_error_table`; None or 0:
    none) and ``method_dof``: component -> its degrees of freedom (column ``dof``).

    Without a method term ``<c>_lo`` / ``_hi`` are the draws' percentile interval (``_nu_eff`` and
    ``_k`` NaN). With one, the shoulder's value +- k u_c, u_c = sqrt(SD_draws^2 + SD_method^2):
    ``coverage_factor_kind`` ``welch_satterthwaite`` takes k = t_((1+level)/2)(nu_eff) with
    nu_eff of SD_draws (draws_usable - 1 degrees of freedom) and SD_method (``method_dof``)
    (:func:`welch_satterthwaite`, :func:`coverage_factor`); ``normal`` takes the normal quantile."""
    if coverage_factor_kind not in COVERAGE_FACTORS:
        raise ValueError(f"uncertainty.coverage_factor must be one of {', '.join(COVERAGE_FACTORS)}, "
                         f"got {coverage_factor_kind!r}")
    out = cohort.copy()
    missing = sorted(set(out["shoulder_id"].astype(str)) - set(results))
    if missing:
        raise InputDataError(None, f"no uncertainty result for cohort shoulder(s) {', '.join(missing)}")
    ids = out["shoulder_id"].astype(str)
    usable = np.array([results[i].get("draws_usable", 0) for i in ids], float)
    nu_d = usable - 1.0
    for c in components:
        get = {k: np.array([results[i].get("intervals", {}).get(c, {}).get(k, np.nan) for i in ids], float)
               for k in ("lo", "hi", "sd")}
        m = float((method_sd or {}).get(c, 0.0) or 0.0)
        if m > 0:
            nu_m = (method_dof or {}).get(c)
            if coverage_factor_kind == "welch_satterthwaite" and (nu_m is None or not float(nu_m) > 0):
                raise InputDataError(None, f"the method error of {c} has no degrees of freedom (column dof of "
                                           "the method-error table); the Welch-Satterthwaite coverage factor needs them")
            nu_m = float(nu_m) if nu_m is not None else np.nan
            nu_eff = welch_satterthwaite([get["sd"], m], [nu_d, nu_m])
            k = coverage_factor(nu_eff, level, coverage_factor_kind)
            half = k * np.sqrt(get["sd"] ** 2 + m ** 2)
            v = out[c].to_numpy(float)
            lo, hi = v - half, v + half
        else:
            lo, hi = get["lo"], get["hi"]
            nu_eff = k = np.full(len(out), np.nan)
        out[f"{c}_lo"], out[f"{c}_hi"], out[f"{c}_sd"] = lo, hi, get["sd"]
        out[f"{c}_annotation_lo"], out[f"{c}_annotation_hi"] = get["lo"], get["hi"]
        out[f"{c}_method_sd"] = m
        out[f"{c}_nu_eff"], out[f"{c}_k"] = nu_eff, k
    out["draws_usable"] = usable.astype(int)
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


def coverage_table(cohort: pd.DataFrame, truth: pd.DataFrame, components, level: float, *,
                   coverage_factor_kind: str) -> pd.DataFrame:
    """Per component and interval kind: shoulders, how many intervals hold the true value, the
    fraction with its Clopper-Pearson interval (at ``level``), whether the nominal level lies in
    it, the mean width, the mean |default - true| [mm] and the median over the shoulders of the
    interval's effective degrees of freedom ``nu_eff`` and coverage factor ``k``.

    Kinds: ``percentile`` (the draws' percentile points; nu_eff, k NaN); ``normal`` (value +- k
    SD_draws, nu_eff = draws_usable - 1 and k as ``coverage_factor_kind`` makes it); with a method
    term ``normal_with_method`` (the reported interval: value +- k total SD with the cohort table's
    ``<c>_k``) and, for comparison, ``normal_with_method_z`` (the same with the normal quantile)."""
    t = truth.assign(shoulder_id=truth["shoulder_id"].astype(str)).set_index("shoulder_id")
    df = cohort[cohort["shoulder_id"].astype(str).isin(t.index)].copy()
    z = float(sps.norm.ppf(0.5 + level / 2.0))
    if "draws_usable" not in df:
        raise InputDataError(None, "the uncertainty cohort table has no column draws_usable")
    nu_d = df["draws_usable"].to_numpy(float) - 1.0
    k_d = coverage_factor(nu_d, level, coverage_factor_kind)
    rows = []
    for c in components:
        true = t.loc[df["shoulder_id"].astype(str), c].to_numpy(float)
        est = df[c].to_numpy(float)
        sd = df[f"{c}_sd"].to_numpy(float)
        plo = df[f"{c}_annotation_lo" if f"{c}_annotation_lo" in df else f"{c}_lo"].to_numpy(float)
        phi = df[f"{c}_annotation_hi" if f"{c}_annotation_hi" in df else f"{c}_hi"].to_numpy(float)
        nan = np.full(len(df), np.nan)
        kinds = [("percentile", plo, phi, nan, nan), ("normal", est - k_d * sd, est + k_d * sd, nu_d, k_d)]
        m = df[f"{c}_method_sd"].to_numpy(float) if f"{c}_method_sd" in df else np.zeros(len(df))
        if np.any(m > 0):
            tot = np.sqrt(sd ** 2 + m ** 2)
            k, nu = df[f"{c}_k"].to_numpy(float), df[f"{c}_nu_eff"].to_numpy(float)
            kinds.append(("normal_with_method", est - k * tot, est + k * tot, nu, k))
            kinds.append(("normal_with_method_z", est - z * tot, est + z * tot, nu, np.full(len(df), z)))
        for kind, lo, hi, nu, k in kinds:
            ok = np.isfinite(lo) & np.isfinite(hi)
            inside = (true >= lo) & (true <= hi) & ok
            n, covered = int(ok.sum()), int(inside.sum())
            ci_lo, ci_hi = binomial_ci(covered, n, level)
            rows.append({"component": c, "interval": kind, "nominal": level, "n_shoulders": n, "covered": covered,
                         "coverage": covered / n if n else np.nan, "ci_low": ci_lo, "ci_high": ci_hi,
                         "nominal_in_ci": bool(ci_lo <= level <= ci_hi) if n else False,
                         "mean_width_mm": float(np.mean((hi - lo)[ok])) if n else np.nan,
                         "mean_abs_error_mm": float(np.mean(np.abs(est - true)[ok])) if n else np.nan,
                         "rms_error_mm": float(np.sqrt(np.mean(((est - true)[ok]) ** 2))) if n else np.nan,
                         "mean_sd_mm": float(np.mean(sd[ok])) if n else np.nan,
                         "method_sd_mm": float(np.mean(m[ok])) if n else np.nan,
                         "nu_eff": float(np.nanmedian(nu[ok])) if n and np.isfinite(nu[ok]).any() else np.nan,
                         "k": float(np.nanmedian(k[ok])) if n and np.isfinite(k[ok]).any() else np.nan})
    return pd.DataFrame(rows)


def coverage_check(covered: int, n: int, nominal: float, level: float) -> bool:
    """Whether ``covered`` of ``n`` intervals is consistent with the nominal coverage: the
    two-sided Clopper-Pearson interval of the proportion at ``level`` holds ``nominal``. With n
    intervals the tolerance is the binomial's own: at nominal 0.95 and n = 32 a coverage of 28 / 32
    (0.875) still passes, 27 / 32 (0.84) does not."""
    lo, hi = binomial_ci(covered, n, level)
    return bool(lo <= nominal <= hi)


__all__ = ["welch_satterthwaite", "coverage_factor", "COVERAGE_FACTORS", "METHOD_ERROR_COLUMNS", "cohort_table", "interval_summary", "draw_cohorts", "draw_statistics", "coverage_table", "binomial_ci",
           "coverage_check", "method_error_table", "sensitivity_method_error", "interval_columns", "METHOD_ERROR_SOURCE", "METHOD_ERROR_KINDS"]
