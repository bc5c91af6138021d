"""Descriptive statistics and the basic tests, thin wrappers of scipy / pingouin /
statsmodels that return plain dictionaries (one per result row)."""

from __future__ import annotations

import contextlib

import numpy as np
import pandas as pd
import pingouin as pg
import statsmodels.formula.api as smf
from scipy import stats


@contextlib.contextmanager
def full_precision():
    """pingouin rounds some output columns (its CI95 to 2 decimals) through its public
    ``options``; results here keep full precision and round only in sentences."""
    saved = dict(pg.options)
    for key in [k for k in pg.options if k.startswith("round.")]:
        del pg.options[key]
    pg.options["round"] = None
    try:
        yield
    finally:
        pg.options.clear()
        pg.options.update(saved)


def _clean(x) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    return a[np.isfinite(a)]


def describe(x) -> dict:
    """n, mean, SD (n - 1), min, max."""
    a = _clean(x)
    return {
        "n": int(a.size),
        "estimate": float(a.mean()) if a.size else np.nan,
        "sd": float(a.std(ddof=1)) if a.size > 1 else np.nan,
        "min": float(a.min()) if a.size else np.nan,
        "max": float(a.max()) if a.size else np.nan,
    }


def shapiro_wilk(x) -> dict:
    """Shapiro-Wilk W and p (scipy; needs at least 3 values)."""
    a = _clean(x)
    if a.size < 3:
        return {"n": int(a.size), "statistic": np.nan, "p": np.nan}
    res = stats.shapiro(a)
    return {"n": int(a.size), "statistic": float(res.statistic), "p": float(res.pvalue)}


def welch_ttest(a, b, alpha: float) -> dict:
    """Welch two-sample t-test of a - b (pingouin): difference, its CI, t, df, p, Cohen's d."""
    x, y = _clean(a), _clean(b)
    with full_precision():
        res = pg.ttest(x, y, correction=True, confidence=1 - alpha).iloc[0]
    lo, hi = (float(v) for v in res[[k for k in res.index if str(k).startswith("CI")][0]])
    return {
        "n": int(x.size + y.size),
        "n_a": int(x.size),
        "n_b": int(y.size),
        "mean_a": float(x.mean()),
        "mean_b": float(y.mean()),
        "sd_a": float(x.std(ddof=1)),
        "sd_b": float(y.std(ddof=1)),
        "estimate": float(x.mean() - y.mean()),
        "ci_low": lo,
        "ci_high": hi,
        "statistic": float(res["T"]),
        "df": float(res["dof"]),
        "p": float(res["p_val"]),
        "cohen_d": float(res["cohen_d"]) * (1.0 if x.mean() >= y.mean() else -1.0),
    }


def pearson(x, y, alpha: float) -> dict:
    """Pearson r with df = n - 2, p and the Fisher-z CI (scipy). A constant ``x`` or ``y`` (or fewer
    than 3 pairs) is not tested: r, p and the CI are NaN (no t is derived from them)."""
    xs, ys = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    ok = np.isfinite(xs) & np.isfinite(ys)
    if ok.sum() < 3 or np.ptp(xs[ok]) == 0 or np.ptp(ys[ok]) == 0:
        return {"n": int(ok.sum()), "estimate": np.nan, "df": int(ok.sum() - 2), "p": np.nan, "ci_low": np.nan,
                "ci_high": np.nan}
    res = stats.pearsonr(xs[ok], ys[ok])
    ci = res.confidence_interval(confidence_level=1 - alpha)
    return {
        "n": int(ok.sum()),
        "estimate": float(res.statistic),
        "df": int(ok.sum() - 2),
        "p": float(res.pvalue),
        "ci_low": float(ci.low),
        "ci_high": float(ci.high),
    }


def ols(data: pd.DataFrame, formula: str, alpha: float):
    """Ordinary least squares (statsmodels): the fitted model and one row per coefficient
    (estimate, SE, t, p, Wald CI) plus a model row (R, R^2, F, its dfs and p)."""
    fit = smf.ols(formula, data=data).fit()
    ci = fit.conf_int(alpha=alpha)
    rows = []
    for term in fit.params.index:
        rows.append(
            {
                "group": term,
                "n": int(fit.nobs),
                "estimate": float(fit.params[term]),
                "se": float(fit.bse[term]),
                "statistic": float(fit.tvalues[term]),
                "df": float(fit.df_resid),
                "p": float(fit.pvalues[term]),
                "ci_low": float(ci.loc[term, 0]),
                "ci_high": float(ci.loc[term, 1]),
            }
        )
    rows.append(
        {
            "group": "model",
            "n": int(fit.nobs),
            "estimate": float(fit.rsquared),
            "r": float(np.sqrt(max(fit.rsquared, 0.0))),
            "r2_adj": float(fit.rsquared_adj),
            "statistic": float(fit.fvalue),
            "df": float(fit.df_model),
            "df2": float(fit.df_resid),
            "p": float(fit.f_pvalue),
        }
    )
    return fit, rows


def line_band(x, y, grid, alpha: float) -> pd.DataFrame:
    """Simple regression y ~ x evaluated on ``grid`` with the confidence band of the mean."""
    d = pd.DataFrame({"x": np.asarray(x, float), "y": np.asarray(y, float)}).dropna()
    fit = smf.ols("y ~ x", data=d).fit()
    pred = fit.get_prediction(pd.DataFrame({"x": np.asarray(grid, float)})).summary_frame(alpha=alpha)
    return pd.DataFrame(
        {"x": np.asarray(grid, float), "fit": pred["mean"].to_numpy(),
         "ci_low": pred["mean_ci_lower"].to_numpy(), "ci_high": pred["mean_ci_upper"].to_numpy()}
    )
