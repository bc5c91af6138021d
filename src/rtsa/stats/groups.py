"""Comparisons of groups: Welch t-test with Cohen's d and its CI, one-way ANOVA with eta^2
and its CI, Tukey HSD for every pair.

The tests themselves come from pingouin (t-test, ANOVA) and statsmodels (Tukey HSD,
Tukey-Kramer for unequal group sizes, as R's ``TukeyHSD``); scipy's noncentral t and F
distributions give the effect-size confidence intervals the way R's ``effectsize`` package
computes them (the CI of the noncentrality parameter, converted to the effect size).

Cohen's d of a Welch test, three definitions (``method``):

* ``"t_to_d"``: d = 2 t / sqrt(df) with the Welch t and df (``effectsize::t_to_d``; what
  ``report::report(t.test(...))`` printed in effectsize < 0.5 and what reproduces the
  thesis's three printed d values from their t and df).
* ``"unpooled"``: d = (mean_a - mean_b) / sqrt((sd_a^2 + sd_b^2) / 2), CI from the
  noncentral t with Welch df (``effectsize::cohens_d(pooled_sd = FALSE)``, current ``report``).
* ``"pooled"``: d with the pooled SD and df = n_a + n_b - 2 (``effectsize::cohens_d()``).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pingouin as pg
from scipy import optimize, stats
from statsmodels.stats.multicomp import pairwise_tukeyhsd

from rtsa.stats.inference import full_precision, welch_ttest

D_METHODS = ("t_to_d", "unpooled", "pooled")


def _clean(x) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    return a[np.isfinite(a)]


def _root_in_ncp(cdf, target: float, start: float) -> float:
    """The noncentrality parameter where the (decreasing in ncp) ``cdf`` equals ``target``."""
    f = lambda ncp: cdf(ncp) - target  # noqa: E731
    lo, hi = start - 1.0, start + 1.0
    step = 1.0
    for _ in range(200):
        if f(lo) > 0 and f(hi) < 0:
            return float(optimize.brentq(f, lo, hi, xtol=1e-10))
        step *= 1.6
        if f(lo) <= 0:
            lo -= step
        if f(hi) >= 0:
            hi += step
    raise ArithmeticError(f"no noncentrality parameter bracketed for target {target}")


def ncp_t_ci(t: float, df: float, level: float) -> tuple[float, float]:
    """Two-sided CI of the noncentrality parameter of an observed t (Steiger & Fouladi 1997;
    as ``effectsize``'s internal ``.get_ncp_t``)."""
    if not (math.isfinite(t) and math.isfinite(df) and df > 0):
        return (math.nan, math.nan)
    a = (1.0 - level) / 2.0
    cdf = lambda ncp: stats.nct.cdf(t, df, ncp)  # noqa: E731
    return (_root_in_ncp(cdf, 1.0 - a, t), _root_in_ncp(cdf, a, t))


def t_to_d(t: float, df: float, level: float) -> dict:
    """d = 2 t / sqrt(df) and its noncentral-t CI (``effectsize::t_to_d``, two-sided)."""
    lo, hi = ncp_t_ci(t, df, level)
    k = 2.0 / math.sqrt(df)
    return {"d": t * k, "ci_low": lo * k, "ci_high": hi * k}


def cohens_d(a, b, pooled_sd: bool, level: float) -> dict:
    """Cohen's d of a - b with the noncentral-t CI, as ``effectsize::cohens_d(pooled_sd=)``."""
    x, y = _clean(a), _clean(b)
    n1, n2 = x.size, y.size
    if n1 < 2 or n2 < 2:
        return {"d": math.nan, "ci_low": math.nan, "ci_high": math.nan, "df": math.nan}
    v1, v2 = x.var(ddof=1), y.var(ddof=1)
    if pooled_sd:
        s = math.sqrt(((n1 - 1) * v1 + (n2 - 1) * v2) / (n1 + n2 - 2))
        df = n1 + n2 - 2
        hn = 1.0 / n1 + 1.0 / n2
    else:
        s = math.sqrt((v1 + v2) / 2.0)
        se2 = v1 / n1 + v2 / n2
        df = se2**2 / ((v1 / n1) ** 2 / (n1 - 1) + (v2 / n2) ** 2 / (n2 - 1))
        hn = se2 / s**2
    d = (x.mean() - y.mean()) / s
    lo, hi = ncp_t_ci(d / math.sqrt(hn), df, level)
    return {"d": float(d), "ci_low": lo * math.sqrt(hn), "ci_high": hi * math.sqrt(hn), "df": float(df)}


def welch_comparison(a, b, alpha: float, d_method: str) -> dict:
    """Welch two-sample t-test of a - b (``inference.welch_ttest``) plus Cohen's d and its
    (1 - alpha) CI by ``d_method`` (see the module docstring)."""
    if d_method not in D_METHODS:
        raise ValueError(f"unknown Cohen's d method {d_method!r}; one of {', '.join(D_METHODS)}")
    x, y = _clean(a), _clean(b)
    if x.size < 2 or y.size < 2:
        raise ValueError(f"a Welch t-test needs two values per group, got {x.size} and {y.size}")
    res = welch_ttest(x, y, alpha)
    if d_method == "t_to_d":
        es = t_to_d(res["statistic"], res["df"], 1 - alpha)
    else:
        es = cohens_d(x, y, pooled_sd=(d_method == "pooled"), level=1 - alpha)
    res.update({"effect_size": es["d"], "es_ci_low": es["ci_low"], "es_ci_high": es["ci_high"],
                "effect_size_type": f"cohens_d ({d_method})"})
    return res


def ncp_f_ci(f: float, df1: float, df2: float, level: float) -> tuple[float, float]:
    """One-sided CI [lower, inf) of the noncentrality of an observed F (``effectsize``'s
    default ``alternative = "greater"`` for eta^2); 0 when F is below its level quantile."""
    if not (math.isfinite(f) and df1 > 0 and df2 > 0):
        return (math.nan, math.nan)
    target = level
    cdf = lambda ncp: stats.ncf.cdf(f, df1, df2, max(ncp, 0.0)) if ncp > 0 else stats.f.cdf(f, df1, df2)  # noqa: E731
    if stats.f.cdf(f, df1, df2) <= target:
        return (0.0, math.inf)
    return (_root_in_ncp(cdf, target, max(f * df1 - df1, 1.0)), math.inf)


def f_to_eta2(f: float, df1: float, df2: float, level: float) -> dict:
    """(Partial) eta^2 = F df1 / (F df1 + df2) with the one-sided noncentral-F CI
    (``effectsize::F_to_eta2``: lambda / (lambda + df1 + df2 + 1))."""
    eta2 = f * df1 / (f * df1 + df2)
    lo, _ = ncp_f_ci(f, df1, df2, level)
    return {"eta2": float(eta2), "ci_low": float(lo / (lo + df1 + df2 + 1)) if math.isfinite(lo) else math.nan,
            "ci_high": 1.0}


def select_groups(data: pd.DataFrame, column: str, min_group_size: int,
                  order: list | None = None) -> tuple[list, list]:
    """Groups of ``column`` (in ``order``, else sorted, as R's factor levels) that have at
    least ``min_group_size`` non-missing rows, and the groups left out with their sizes."""
    counts = data[column].dropna().astype(str).value_counts()
    levels = [str(g) for g in order if str(g) in counts.index] if order else sorted(counts.index)
    levels += sorted(set(counts.index) - set(levels))
    kept = [g for g in levels if counts[g] >= min_group_size]
    left = [(g, int(counts[g])) for g in levels if counts[g] < min_group_size]
    return kept, left


def one_way_anova(data: pd.DataFrame, dv: str, between: str, alpha: float) -> dict:
    """Classic one-way ANOVA (pingouin, type II sums of squares = R's ``aov`` for one factor):
    F(df1, df2), p and eta^2 with its CI."""
    d = data[[dv, between]].dropna()
    d = d.assign(**{between: d[between].astype(str)})
    k = d[between].nunique()
    if k < 2 or len(d) - k < 1:
        raise ValueError(f"an ANOVA of {dv} by {between} needs two groups and residual df, "
                         f"got {k} group(s) and {len(d)} value(s)")
    with full_precision():
        res = pg.anova(data=d, dv=dv, between=between, detailed=True)
    row = res.iloc[0]
    within = res.iloc[1]
    p_col = [c for c in res.columns if str(c).lower().replace("-", "_") in ("p_unc", "p_val")][0]
    f, df1, df2 = float(row["F"]), float(row["DF"]), float(within["DF"])
    es = f_to_eta2(f, df1, df2, 1 - alpha)
    return {"n": int(len(d)), "k": int(k), "statistic": f, "df1": df1, "df2": df2, "p": float(row[p_col]),
            "effect_size": es["eta2"], "es_ci_low": es["ci_low"], "es_ci_high": es["ci_high"],
            "effect_size_type": "eta2"}


def tukey_hsd(data: pd.DataFrame, dv: str, between: str, alpha: float,
              order: list | None = None) -> pd.DataFrame:
    """Tukey HSD of every pair (statsmodels; Tukey-Kramer for unequal sizes, as R's
    ``TukeyHSD(aov(dv ~ between))``). One row per pair, named as R names it, "B-A" with
    diff = mean(B) - mean(A), B after A in the level order (``order`` or sorted)."""
    d = data[[dv, between]].dropna()
    g = d[between].astype(str).to_numpy()
    levels = [str(x) for x in order] if order else sorted(set(g))
    rank = {lvl: i for i, lvl in enumerate(levels)}
    res = pairwise_tukeyhsd(d[dv].to_numpy(float), g, alpha=alpha)
    uniq = list(res.groupsunique)
    rows = []
    means = d.groupby(g)[dv].mean()
    sizes = d.groupby(g)[dv].size()
    pairs = [(i, j) for i in range(len(uniq)) for j in range(i + 1, len(uniq))]
    for (i, j), diff, ci, p in zip(pairs, res.meandiffs, res.confint, res.pvalues):
        a, b = str(uniq[i]), str(uniq[j])
        lo, hi = float(ci[0]), float(ci[1])
        if rank.get(a, 0) > rank.get(b, 0):  # name as "later - earlier" in the level order
            a, b, diff, lo, hi = b, a, -diff, -hi, -lo
        rows.append({"comparison": f"{b}-{a}", "group_a": b, "group_b": a, "n_a": int(sizes[b]),
                     "n_b": int(sizes[a]), "mean_a": float(means[b]), "mean_b": float(means[a]),
                     "diff": float(diff), "ci_low": lo, "ci_high": hi, "p_adj": float(p),
                     "significant": bool(p < alpha)})
    # R's order: for each earlier level, the later levels in order (trt1-ctrl, trt2-ctrl, trt2-trt1).
    rows.sort(key=lambda r: (rank.get(r["group_b"], 0), rank.get(r["group_a"], 0)))
    return pd.DataFrame(rows)
