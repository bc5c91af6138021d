"""Numbers and words of result sentences, in the style of the thesis (R's `report` package).

Interpretation thresholds, so that a word can be traced:

* p-values: "statistically significant" when p < alpha (the caller's, from the config), else
  "statistically not significant" (the R `report` package's words, :func:`significance`); the
  chapters' sentences add the level, "... at alpha = 0.05" (:func:`significance_at`), in one wording
  across the magnification and cohort chapters.
* effect sizes at small df carry a caution (:func:`small_df_caution`, the config's ``min_df``).
* an analysis its data do not allow says so: "... not computable: <reason>" (:func:`two_group_problem`,
  :func:`groups_problem`, :func:`constant_predictor`), never inf or NA.
* Cohen's d and Pearson r: :func:`magnitude` with the thresholds of the config's
  ``cohort.effect_sizes`` (Cohen 1988, as `effectsize::interpret_cohens_d` / `interpret_r`;
  docs/cohort.md).
* R^2 of a linear model (Cohen 1988, as `effectsize::interpret_r2` default; :func:`r2_power`):
  < 0.02 very weak, < 0.13 weak, < 0.26 moderate, otherwise substantial.
"""

from __future__ import annotations

import math


def num(x: float, digits: int = 2) -> str:
    """A number with fixed decimals; NaN becomes 'NA' (as R prints it)."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "NA"
    out = f"{x:.{digits}f}"
    return "0." + "0" * digits if out in ("-0." + "0" * digits,) else out


def pval(p: float, digits: int = 3) -> str:
    """'p = 0.068', 'p < 0.001'."""
    if p is None or math.isnan(p):
        return "p = NA"
    if p < 10 ** (-digits):
        return f"p < {10 ** (-digits):.{digits}f}"
    return f"p = {p:.{digits}f}"


def significance(p: float, alpha: float) -> str:
    return "statistically significant" if p < alpha else "statistically not significant"


def significance_at(p: float, alpha: float) -> str:
    """'statistically significant at alpha = 0.05' (or '... not significant ...'): the one wording of
    the chapters' sentences."""
    return f"{significance(p, alpha)} at alpha = {alpha:g}"


def small_df_caution(df: float, min_df: float, key: str, what: str = "Cohen's d") -> str:
    """"" at ``df >= min_df``, else a caution for the sentence: below it the effect size is biased
    upwards (Hedges' correction J = 1 - 3 / (4 df - 1): by 1/J - 1, e.g. 8 % at df 10, 75 % at df 2
    for Cohen's d) and its interval spans most of the scale, so its word is not to be relied on.
    ``key``: the config key of ``min_df``."""
    if df is None or not math.isfinite(df) or df >= min_df:
        return ""
    j = 1.0 - 3.0 / (4.0 * df - 1.0) if df > 0.25 else 0.0  # J <= 0 at df <= 1: no finite correction
    bias = 1.0 / j - 1.0 if j > 0 else math.inf
    big = f"by about {100 * bias:.0f} %" if bias < 1.0 else "more than twofold"
    head = f"; caution: df = {num(df)} is below {min_df:g} ({key}): at this df"
    if what == "Cohen's d":
        return f"{head} Cohen's d overstates the effect {big} (Hedges' J) and its interval is wide"
    return f"{head} {what} is biased upwards (Cohen's d {big}, Hedges' J) and its interval is wide"


def two_group_problem(a, b, names: tuple[str, str] = ("the first group", "the second group")) -> str:
    """Why a Welch t-test of ``a`` against ``b`` is not computable ("" if it is): fewer than two
    finite values in a group, or no variation within either group (t would be infinite)."""
    import numpy as np

    x, y = (np.asarray(v, dtype=float) for v in (a, b))
    x, y = x[np.isfinite(x)], y[np.isfinite(y)]
    if x.size < 2 or y.size < 2:
        return (f"{x.size} value(s) in {names[0]}, {y.size} in {names[1]}; a Welch t-test needs at least 2 "
                f"per group")
    if np.ptp(x) == 0 and np.ptp(y) == 0:
        return f"no variation within {names[0]} or {names[1]} (each group constant), so t is not finite"
    return ""


def groups_problem(values, groups) -> str:
    """Why a one-way ANOVA (and Tukey's HSD) of ``values`` by ``groups`` is not computable ("" if it
    is): fewer than two groups, no residual degree of freedom, or no variation within the groups."""
    import pandas as pd

    d = pd.DataFrame({"v": pd.to_numeric(pd.Series(list(values)), errors="coerce"),
                      "g": pd.Series(list(groups), dtype="string")}).dropna()
    k = d["g"].nunique()
    if k < 2:
        return f"{k} group(s); an ANOVA needs at least 2"
    if len(d) - k < 1:
        return f"{len(d)} value(s) in {k} groups: no group with two values, no residual degree of freedom"
    within = float((d["v"] - d.groupby("g")["v"].transform("mean")).pow(2).sum())
    if within == 0.0:
        return "no variation within the groups (every group constant), so F is not finite"
    return ""


def direction(estimate: float) -> str:
    return "positive" if estimate > 0 else ("negative" if estimate < 0 else "null")


def r2_power(r2: float) -> str:
    return "very weak" if r2 < 0.02 else "weak" if r2 < 0.13 else "moderate" if r2 < 0.26 else "substantial"


def ci(lo: float, hi: float, *, level: int, digits: int = 2) -> str:
    return f"{level}% CI [{num(lo, digits)}, {num(hi, digits)}]"


def magnitude(value: float, thresholds, labels=("very small", "small", "medium", "large")) -> str:
    """The word for |value| by ascending ``thresholds`` (len(labels) - 1 of them), e.g. Cohen's d
    with (0.2, 0.5, 0.8): < 0.2 'very small', < 0.5 'small', < 0.8 'medium', else 'large'."""
    if value is None or math.isnan(value):
        return "NA"
    cuts = [float(t) for t in thresholds]
    if len(cuts) != len(labels) - 1 or cuts != sorted(cuts):
        raise ValueError(f"need {len(labels) - 1} ascending thresholds for {labels}, got {thresholds}")
    a = abs(value)
    for cut, label in zip(cuts, labels):
        if a < cut:
            return label
    return labels[-1]


def normality(sw: dict, alpha: float, digits: int = 3) -> str:
    """The words of a Shapiro-Wilk result (``shapiro_wilk``'s n, statistic, p) after "<variable> ...":
    no test below 3 values; p >= alpha is no evidence against normality (not a proof of it)."""
    if sw["n"] < 3 or sw["p"] != sw["p"]:
        return f"was not tested for normality (Shapiro-Wilk needs at least 3 values, n = {sw['n']})"
    words = "showed no evidence against normality" if sw["p"] >= alpha else "deviated from normality"
    return f"{words} (Shapiro-Wilk W = {num(sw['statistic'], digits)}, {pval(sw['p'])}, n = {sw['n']})"


def constant_predictor(x, y, names: tuple[str, str]) -> str:
    """"<name> is constant" for the first of ``x``, ``y`` whose finite pairs do not vary, else ""."""
    import numpy as np

    xs, ys = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    ok = np.isfinite(xs) & np.isfinite(ys)
    for a, name in ((xs[ok], names[0]), (ys[ok], names[1])):
        if a.size and np.ptp(a) == 0:
            return f"{name} is constant"
    return f"fewer than 3 values ({int(ok.sum())})" if ok.sum() < 3 else ""
