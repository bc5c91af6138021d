"""Numbers and words of result sentences, in the style of the thesis (R's `report` package).

Interpretation thresholds, so that a word can be traced:

* p-values: "statistically significant" when p < alpha (the caller's, from the config; default 0.05).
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
