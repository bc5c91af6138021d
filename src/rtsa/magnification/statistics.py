"""Statistics of the magnification study (thesis 4.1, 4.7, 5.1) as result tables.

Every row carries the sentence the thesis would print for it. Column contract of
``statistics.tsv`` (later stages and the report read it): name, groups, n, statistic, df1, df2,
p, estimate, sd, min, max, se, ci_low, ci_high, sentence - the vocabulary of the cohort
statistics (``rtsa.cohort.statistics``): ``groups`` is the group or comparison a row is about,
``df1``/``df2`` the (first/second) degrees of freedom. The descriptive row with
name == "magnification" and groups == "all" holds the cohort's mean (estimate), SD, min and
max in percent; the geometry stage bounds its magnification scan with min and max.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from rtsa.stats import sentences as s
from rtsa.stats.agreement import icc21
from rtsa.stats.inference import describe, line_band, ols, pearson, shapiro_wilk, welch_ttest

STAT_COLUMNS = ["name", "groups", "n", "statistic", "df1", "df2", "p", "estimate", "sd", "min", "max",
                "se", "ci_low", "ci_high", "sentence"]
# the statistics helpers' keys -> the table's columns
_COLUMN_NAMES = {"group": "groups", "df": "df1"}
SEX_WORDS = {"all": "all patients", "F": "female patients", "M": "male patients"}


def _pct(x):
    return f"{s.num(x)}%"


def study_statistics(cohort: pd.DataFrame, alpha: float) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Descriptives, Shapiro-Wilk, Welch t-test by sex, OLS M ~ weight + height, Pearson r.

    Returns (statistics rows, regression lines with 95 % bands for Fig. 72).
    """
    if len(cohort) < 3:
        raise ValueError(f"the cohort has {len(cohort)} included image(s); see exclusions.tsv for why")
    m = cohort["magnification_pct"]
    groups = {"all": cohort, "F": cohort[cohort.sex == "F"], "M": cohort[cohort.sex == "M"]}
    rows = []
    for g, d in groups.items():
        desc = describe(d["magnification_pct"])
        who = "" if g == "all" else f" in {SEX_WORDS[g]}"
        rows.append({"name": "magnification", "group": g, **desc,
                     "sentence": f"The average magnification factor{who} was {_pct(desc['estimate'])} "
                                 f"(standard deviation {_pct(desc['sd'])}, range "
                                 f"{_pct(desc['min'])}-{_pct(desc['max'])}, n = {desc['n']})."})
    for g, d in groups.items():
        sw = shapiro_wilk(d["magnification_pct"])
        normal = "normally distributed" if sw["p"] >= alpha else "not normally distributed"
        who = "" if g == "all" else f" in {SEX_WORDS[g]}"
        rows.append({"name": "shapiro_wilk", "group": g, **sw,
                     "sentence": f"The magnification factor{who} was {normal} (Shapiro-Wilk normality "
                                 f"test W = {s.num(sw['statistic'], 3)}, {s.pval(sw['p'])})."})

    t = welch_ttest(groups["M"]["magnification_pct"], groups["F"]["magnification_pct"], alpha)
    higher = "higher" if t["estimate"] > 0 else "lower"
    sig = "significant" if t["p"] < alpha else "not significant"
    rows.append({
        "name": "welch_t_sex", "group": "M-F", "n": t["n"], "statistic": t["statistic"], "df": t["df"],
        "p": t["p"], "estimate": t["estimate"], "ci_low": t["ci_low"], "ci_high": t["ci_high"],
        "sentence": f"A {higher} radiographic magnification was observed in male (mean {_pct(t['mean_a'])}, "
                    f"standard deviation {_pct(t['sd_a'])}) than in female patients (mean "
                    f"{_pct(t['mean_b'])}, standard deviation {_pct(t['sd_b'])}); the difference was {sig} "
                    f"(difference = {s.num(t['estimate'])}, {s.ci(t['ci_low'], t['ci_high'])}, Welch Two "
                    f"Sample t-test t({s.num(t['df'])}) = {s.num(t['statistic'])}, {s.pval(t['p'])}; "
                    f"Cohen's d = {s.num(t['cohen_d'])}).",
    })

    _, coef = ols(cohort, "magnification_pct ~ weight_kg + height_cm", alpha)
    model = coef[-1]
    effects = []
    for r in coef[:-1]:
        term = r["group"]
        label = {"Intercept": "intercept", "weight_kg": "weight", "height_cm": "height"}.get(term, term)
        unit = {"weight_kg": " % per kg", "height_cm": " % per cm"}.get(term, " %")
        r2 = {k: v for k, v in r.items() if k != "group"}
        sentence = (f"The effect of {label} is {s.significance(r['p'], alpha)} and {s.direction(r['estimate'])} "
                    f"(beta = {s.num(r['estimate'], 3)}{unit}, SE = {s.num(r['se'], 3)}, "
                    f"{s.ci(r['ci_low'], r['ci_high'], 3)}, t({s.num(r['df'], 0)}) = {s.num(r['statistic'])}, "
                    f"{s.pval(r['p'])}).")
        if term != "Intercept":
            effects.append(sentence)
        rows.append({"name": "ols_weight_height", "group": label, **r2, "sentence": sentence})
    rows.append({
        "name": "ols_weight_height", "group": "model", "n": model["n"], "statistic": model["statistic"],
        "df": model["df"], "df2": model["df2"], "p": model["p"], "estimate": model["estimate"],
        "sentence": f"A linear model was fitted to predict radiographic magnification with patients' height "
                    f"and weight. The model's explanatory power is {s.r2_power(model['estimate'])} "
                    f"(R2 = {s.num(model['estimate'])}, R = {s.num(model['r'])}, F({s.num(model['df'], 0)}, "
                    f"{s.num(model['df2'], 0)}) = {s.num(model['statistic'])}, {s.pval(model['p'])}). "
                    + " ".join(effects),
    })

    lines = []
    for var, label, unit in (("weight_kg", "weight", "kg"), ("height_cm", "height", "cm")):
        r = pearson(cohort[var], m, alpha)
        rows.append({
            "name": f"pearson_{label}", "group": "all", **r,
            "sentence": f"Between radiographic magnification and {label} was a {s.direction(r['estimate'])} "
                        f"correlation, r({r['df']}) = {s.num(r['estimate'])}, {s.ci(r['ci_low'], r['ci_high'])}, "
                        f"{s.pval(r['p'])}.",
        })
        x = cohort[var].to_numpy(float)
        grid = np.linspace(np.nanmin(x), np.nanmax(x), 60)
        band = line_band(x, m, grid, alpha)
        band.insert(0, "predictor", var)
        lines.append(band)
    table = pd.DataFrame(rows).rename(columns=_COLUMN_NAMES).reindex(columns=STAT_COLUMNS)
    return table, pd.concat(lines, ignore_index=True)


def icc_table(per_image: pd.DataFrame, main_observer: str, include_main: bool) -> pd.DataFrame:
    """ICC(2,1) over the images read by every independent observer (and the main one if asked)."""
    others = per_image[per_image.observer != main_observer]
    subset = others["image_id"].unique()
    data = per_image[per_image.image_id.isin(subset)]
    if not include_main:
        data = data[data.observer != main_observer]
    res = icc21(data, "image_id", "observer", "magnification_pct")
    who = "including" if include_main else "not including"
    res.update({
        "name": "icc_2_1",
        "main_observer_included": bool(include_main),
        "sentence": f"The agreement between the observers in evaluating the magnification of radiographs "
                    f"was {icc_words(res['icc'])} (inter-rater ICC(2,1) = {s.num(res['icc'], 3)}, 95% "
                    f"confidence interval {s.num(res['ci_low'], 3)}-{s.num(res['ci_high'], 3)}; "
                    f"{res['n_raters']} observers, {who} the main observer, {res['n_targets']} radiographs).",
    })
    cols = ["name", "icc", "ci_low", "ci_high", "F", "df1", "df2", "p", "n_targets", "n_raters", "raters",
            "main_observer_included", "sentence"]
    return pd.DataFrame([res])[cols]


def icc_words(icc: float) -> str:
    """Koo & Li (2016): < 0.5 poor, < 0.75 moderate, < 0.9 good, otherwise excellent."""
    return "poor" if icc < 0.5 else "moderate" if icc < 0.75 else "good" if icc < 0.9 else "excellent"


def validation_table(per_image: pd.DataFrame, truth: pd.DataFrame) -> pd.DataFrame:
    """Measured minus true magnification per reading, and summary rows per observer and overall."""
    d = per_image.merge(truth[["image_id", "true_magnification_pct"]], on="image_id", how="inner")
    d["error_pct"] = d["magnification_pct"] - d["true_magnification_pct"]
    rows = d[["image_id", "observer", "magnification_pct", "true_magnification_pct", "error_pct"]].copy()
    rows.insert(0, "row", "reading")
    summaries = []
    for who, g in [("all", d), *sorted(d.groupby("observer"))]:
        e = g["error_pct"]
        summaries.append({"row": "summary", "image_id": "", "observer": who, "n": len(e),
                          "mean_error_pct": e.mean(), "sd_error_pct": e.std(ddof=1),
                          "mae_pct": e.abs().mean(), "max_abs_error_pct": e.abs().max()})
    return pd.concat([rows, pd.DataFrame(summaries)], ignore_index=True)
