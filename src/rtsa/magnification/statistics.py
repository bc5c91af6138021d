"""Statistics of the magnification study (thesis 4.1, 4.7, 5.1) as result tables.

Every row carries the sentence the thesis would print for it. The columns of ``statistics.tsv``
(later stages and the report read it) are its contract's (:data:`rtsa.magnification.targets.STATISTICS`):
name, groups, n, statistic, df1, df2, p, estimate, sd, min, max, se, ci_low, ci_high, sentence - the vocabulary of the cohort
statistics (``rtsa.cohort.statistics``): ``groups`` is the group or comparison a row is about,
``df1``/``df2`` the (first/second) degrees of freedom. The descriptive row with
name == "magnification" and groups == "all" holds the cohort's mean (estimate), SD, min and
max in percent; the geometry stage bounds its magnification scan with min and max.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from rtsa.magnification import targets
from rtsa.stats import describe, icc21, line_band, ols, pearson, shapiro_wilk, welch_ttest
from rtsa.stats import sentences as s

STAT_COLUMNS = targets.STATISTICS.columns
# the statistics helpers' keys -> the table's columns
_COLUMN_NAMES = {"group": "groups", "df": "df1"}
SEX_WORDS = {"all": "all patients", "F": "female patients", "M": "male patients"}


def _pct(x):
    return f"{s.num(x)}%"


def study_statistics(cohort: pd.DataFrame, alpha: float, min_df: float) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Descriptives, Shapiro-Wilk, Welch t-test by sex, OLS M ~ weight + height, Pearson r
    (``min_df``: config magnification.effect_size_min_df, below it Cohen's d carries a caution).

    Returns (statistics rows, regression lines with (1 - alpha) bands for Fig. 72).
    """
    if len(cohort) < 3:
        raise ValueError(f"the cohort has {len(cohort)} included image(s); see exclusions.tsv for why")
    m = cohort["magnification_pct"]
    groups = {"all": cohort, "F": cohort[cohort.sex == "F"], "M": cohort[cohort.sex == "M"]}
    level = int(round(100 * (1 - alpha)))  # of the confidence intervals [%]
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
        who = "" if g == "all" else f" in {SEX_WORDS[g]}"
        rows.append({"name": "shapiro_wilk", "group": g, **sw,
                     "sentence": f"The magnification factor{who} {s.normality(sw, alpha, 3)}."})

    why = s.two_group_problem(groups["M"]["magnification_pct"], groups["F"]["magnification_pct"],
                              ("male patients", "female patients"))
    if why:  # a row that says why, no t (not +-inf)
        rows.append({"name": "welch_t_sex", "group": "M-F", "n": int(len(cohort)),
                     "sentence": f"The difference of radiographic magnification between male and female patients "
                                 f"was not tested, not computable: {why}."})
    else:
        t = welch_ttest(groups["M"]["magnification_pct"], groups["F"]["magnification_pct"], alpha)
        higher = "higher" if t["estimate"] > 0 else "lower"
        caution = s.small_df_caution(t["df"], min_df, "magnification.effect_size_min_df")
        rows.append({
            "name": "welch_t_sex", "group": "M-F", "n": t["n"], "statistic": t["statistic"], "df": t["df"],
            "p": t["p"], "estimate": t["estimate"], "ci_low": t["ci_low"], "ci_high": t["ci_high"],
            "sentence": f"A {higher} radiographic magnification was observed in male (mean {_pct(t['mean_a'])}, "
                        f"standard deviation {_pct(t['sd_a'])}) than in female patients (mean "
                        f"{_pct(t['mean_b'])}, standard deviation {_pct(t['sd_b'])}); the difference was "
                        f"{s.significance_at(t['p'], alpha)} (difference = {s.num(t['estimate'])}, "
                        f"{s.ci(t['ci_low'], t['ci_high'], level=level)}, Welch Two Sample t-test t({s.num(t['df'])}) "
                        f"= {s.num(t['statistic'])}, {s.pval(t['p'])}; Cohen's d = {s.num(t['cohen_d'])}{caution}).",
        })

    # a constant weight or height (or too few images for two predictors): no regression (its
    # coefficients would be arbitrary), one model row that says why
    why = next((w for w in (s.constant_predictor(cohort[v], m, (lab, "the magnification"))
                            for v, lab in (("weight_kg", "weight"), ("height_cm", "height"))) if w), "")
    n_pairs = int((cohort[["weight_kg", "height_cm"]].notna().all(axis=1) & np.isfinite(m)).sum())
    why = why or (f"fewer than 4 images with weight and height ({n_pairs})" if n_pairs < 4 else "")
    coef = [] if why else ols(cohort, "magnification_pct ~ weight_kg + height_cm", alpha)[1]
    if why:
        rows.append({"name": "ols_weight_height", "group": "model", "n": n_pairs,
                     "sentence": f"The linear model of radiographic magnification on height and weight was not "
                                 f"fitted, not computable: {why}."})
    model = coef[-1] if coef else None
    effects = []
    for r in coef[:-1]:
        term = r["group"]
        label = {"Intercept": "intercept", "weight_kg": "weight", "height_cm": "height"}.get(term, term)
        unit = {"weight_kg": " % per kg", "height_cm": " % per cm"}.get(term, " %")
        r2 = {k: v for k, v in r.items() if k != "group"}
        sentence = (f"The effect of {label} is {s.significance_at(r['p'], alpha)} and {s.direction(r['estimate'])} "
                    f"(beta = {s.num(r['estimate'], 3)}{unit}, SE = {s.num(r['se'], 3)}, "
                    f"{s.ci(r['ci_low'], r['ci_high'], level=level, digits=3)}, t({s.num(r['df'], 0)}) = {s.num(r['statistic'])}, "
                    f"{s.pval(r['p'])}).")
        if term != "Intercept":
            effects.append(sentence)
        rows.append({"name": "ols_weight_height", "group": label, **r2, "sentence": sentence})
    if model is not None:
        rows.append({
            "name": "ols_weight_height", "group": "model", "n": model["n"], "statistic": model["statistic"],
            "df": model["df"], "df2": model["df2"], "p": model["p"], "estimate": model["estimate"],
            "sentence": f"A linear model was fitted to predict radiographic magnification with patients' height "
                        f"and weight. The model's explanatory power is {s.r2_power(model['estimate'])} "
                        f"(R2 = {s.num(model['estimate'])}, R = {s.num(model['r'])}, F({s.num(model['df'], 0)}, "
                        f"{s.num(model['df2'], 0)}) = {s.num(model['statistic'])}, {s.pval(model['p'])}, "
                        f"{s.significance_at(model['p'], alpha)}). "
                        + " ".join(effects),
        })

    lines = []
    for var, label, unit in (("weight_kg", "weight", "kg"), ("height_cm", "height", "cm")):
        r = pearson(cohort[var], m, alpha)
        why = s.constant_predictor(cohort[var], m, (label, "the magnification"))
        rows.append({
            "name": f"pearson_{label}", "group": "all", **r,
            "sentence": f"The correlation between radiographic magnification and {label} was not tested, not "
                        f"computable: {why}."
                        if why else
                        f"Between radiographic magnification and {label} was a {s.direction(r['estimate'])} "
                        f"correlation, r({r['df']}) = {s.num(r['estimate'])}, {s.ci(r['ci_low'], r['ci_high'], level=level)}, "
                        f"{s.pval(r['p'])}, {s.significance_at(r['p'], alpha)}.",
        })
        x = cohort[var].to_numpy(float)
        grid = np.linspace(np.nanmin(x), np.nanmax(x), 60)
        band = line_band(x, m, grid, alpha)
        band.insert(0, "predictor", var)
        lines.append(band)
    table = pd.DataFrame(rows).rename(columns=_COLUMN_NAMES).reindex(columns=STAT_COLUMNS)
    return table, pd.concat(lines, ignore_index=True)


def icc_table(per_image: pd.DataFrame, main_observer: str, include_main: bool,
              not_raters: tuple[str, ...] = ()) -> pd.DataFrame:
    """ICC(2,1) over the images read by every independent observer (and the main one if asked);
    the observers ``not_raters`` (the automatic reading) are left out."""
    per_image = per_image[~per_image.observer.isin(not_raters)]
    others = per_image[per_image.observer != main_observer]
    subset = others["image_id"].unique()
    data = per_image[per_image.image_id.isin(subset)]
    if not include_main:
        data = data[data.observer != main_observer]
    who = "including" if include_main else "not including"
    cols = ["name", "icc", "ci_low", "ci_high", "F", "df1", "df2", "p", "n_targets", "n_raters", "raters",
            "main_observer_included", "sentence"]
    raters = sorted(data["observer"].unique())
    reason = (f"fewer than two observers read the same radiographs (observers besides the main observer "
              f"'{main_observer}': {', '.join(sorted(others['observer'].unique())) or 'none'}; the main observer "
              f"{'joins' if include_main else 'does not join'} the ICC, magnification.icc_include_main_observer)"
              ) if len(raters) < 2 else ""
    if not reason:
        try:
            res = icc21(data, "image_id", "observer", "magnification_pct")
        except ValueError as exc:  # too few radiographs read by every observer
            reason = str(exc)
    if reason:
        return pd.DataFrame([{"name": "icc_2_1", "n_targets": int(data["image_id"].nunique()),
                              "n_raters": len(raters), "raters": ",".join(raters),
                              "main_observer_included": bool(include_main),
                              "sentence": f"Inter-observer agreement (ICC(2,1)) not computable: {reason}."}]
                            ).reindex(columns=cols)
    res.update({
        "name": "icc_2_1",
        "main_observer_included": bool(include_main),
        "sentence": f"The agreement between the observers in evaluating the magnification of radiographs "
                    f"was {icc_words(res['icc'])} (inter-rater ICC(2,1) = {s.num(res['icc'], 3)}, 95% "
                    f"confidence interval {s.num(res['ci_low'], 3)}-{s.num(res['ci_high'], 3)}; "
                    f"{res['n_raters']} observers, {who} the main observer, {res['n_targets']} radiographs).",
    })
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


def bland_altman(a, b) -> dict:
    """Bland-Altman of a - b: bias, SD of the differences and the 95 % limits of agreement."""
    d = np.asarray(a, float) - np.asarray(b, float)
    bias, sd = float(d.mean()), float(d.std(ddof=1))
    return {"n_targets": len(d), "bias": bias, "sd": sd, "loa_low": bias - 1.96 * sd, "loa_high": bias + 1.96 * sd}


def auto_agreement_table(per_image: pd.DataFrame, main_observer: str, auto_observer: str,
                         auto_enabled: bool = True) -> pd.DataFrame:
    """Agreement of the automatic reading with the observers, in percentage points of M.

    Rows: ICC(2,1) of main and auto (every image both read); ICC(2,1) of the independent
    observers without and with auto as one more rater (the images all of them read);
    Bland-Altman of auto - main and of auto - the independent observers' mean. Without automatic
    readings (the reader switched off, ``auto_enabled`` false, or no film read) or without the main
    observer's, one row ``auto_agreement`` whose sentence says why it is not computable."""
    wide = per_image.pivot_table(index="image_id", columns="observer", values="magnification_pct")
    independent = sorted(o for o in wide.columns if o not in (main_observer, auto_observer))
    rows = []

    def icc_row(name, raters, what):
        d = wide[raters].dropna()
        long = d.reset_index().melt(id_vars="image_id", var_name="observer", value_name="magnification_pct")
        res = icc21(long, "image_id", "observer", "magnification_pct")
        rows.append({"name": name, "raters": ",".join(raters), "n_targets": res["n_targets"],
                     "n_raters": res["n_raters"], "icc": res["icc"], "ci_low": res["ci_low"],
                     "ci_high": res["ci_high"],
                     "sentence": f"The agreement {what} was {icc_words(res['icc'])} (ICC(2,1) = "
                                 f"{s.num(res['icc'], 3)}, 95% confidence interval {s.num(res['ci_low'], 3)}-"
                                 f"{s.num(res['ci_high'], 3)}; {res['n_raters']} raters, {res['n_targets']} radiographs)."})

    def ba_row(name, a, b, what):
        ok = a.notna() & b.notna()
        r = bland_altman(a[ok], b[ok])
        rows.append({"name": name, "raters": what[0], **r,
                     "sentence": f"The automatic reading differed from {what[1]} by {s.num(r['bias'], 3)} percentage "
                                 f"points on average (limits of agreement {s.num(r['loa_low'], 3)} to "
                                 f"{s.num(r['loa_high'], 3)}, n = {r['n_targets']})."})

    cols = ["name", "raters", "n_targets", "n_raters", "icc", "ci_low", "ci_high", "bias", "sd", "loa_low",
            "loa_high", "sentence"]
    both = (wide[[auto_observer, main_observer]].dropna() if {auto_observer, main_observer} <= set(wide.columns)
            else wide.iloc[:0])
    reason = ("the automatic reader is switched off (magnification.autoread.enabled: false)" if not auto_enabled
              else f"the automatic reader read none of the films ('{auto_observer}' has no reading; "
                   f"results/magnification/autoread.tsv gives each refusal's reason)" if auto_observer not in wide.columns
              else f"the main observer '{main_observer}' has no reading" if main_observer not in wide.columns
              else f"fewer than two radiographs read by both the automatic reader and the main observer "
                   f"({len(both)})" if len(both) < 2 else "")
    if reason:
        return pd.DataFrame([{"name": "auto_agreement", "raters": f"{auto_observer},{main_observer}",
                              "n_targets": len(both), "sentence": f"Agreement of the automatic reading not "
                                                                  f"computable: {reason}."}]).reindex(columns=cols)
    icc_row("icc_auto_main", [main_observer, auto_observer], "between the automatic reading and the main observer")
    if len(independent) >= 2:
        icc_row("icc_independent", independent, "between the independent observers")
        icc_row("icc_independent_auto", [*independent, auto_observer],
                "between the independent observers and the automatic reading as one more rater")
    ba_row("bland_altman_auto_main", wide[auto_observer], wide[main_observer],
           (f"{auto_observer}-{main_observer}", "the main observer"))
    if independent:
        mean_ind = wide[independent].dropna().mean(axis=1).reindex(wide.index)
        ba_row("bland_altman_auto_independent", wide[auto_observer], mean_ind,
               (f"{auto_observer}-mean({','.join(independent)})", "the independent observers' mean"))
    return pd.DataFrame(rows).reindex(columns=cols)


TILT_BINS_DEG = (0.0, 5.0, 10.0, 15.0, 20.0)
CONDITIONS = ("field", "photometric", "dose_quanta", "overlap", "tilt", "enhancement", "encoding")
CONDITION_COLUMNS = ["condition", "level", "n_films", "n_readable", "n_read", "read_fraction", "mean_error_pct",
                     "mae_pct", "max_abs_error_pct", "n_unreadable", "n_unreadable_refused", "n_refused_without_reason"]


def _tilt_level(deg: float) -> str:
    a = abs(float(deg))
    for lo, hi in zip(TILT_BINS_DEG[:-1], TILT_BINS_DEG[1:]):
        if a < hi or hi == TILT_BINS_DEG[-1]:
            return f"{lo:g}-{hi:g} deg"
    return f">{TILT_BINS_DEG[-1]:g} deg"


def conditions_table(autoread: pd.DataFrame, per_image: pd.DataFrame, truth: pd.DataFrame,
                     auto_observer: str) -> pd.DataFrame:
    """The automatic reading by imaging condition (demo only): per level of each condition of the
    truth (:data:`CONDITIONS`; the in-plane tilt in bins of :data:`TILT_BINS_DEG`) the films the
    reader was given (``autoread``: every film not flagged in the sheet), the readable ones (truth
    ``readable``), how many it read (status read and a measured reading of ``auto_observer``), the
    read fraction, the error of its readings against the truth (percentage points), the films
    unreadable on purpose and how many of them it refused, and refusals without a reason; one row
    ``all`` and one per kind of unreadable film (condition ``unreadable``)."""
    films = truth.drop(columns=[c for c in ("status", "reason") if c in truth.columns])  # the cohort's status is not the reader's
    d = autoread[["image_id", "status", "reason"]].merge(films, on="image_id", how="left", validate="one_to_one")
    auto = per_image.loc[per_image.observer == auto_observer, ["image_id", "magnification_pct"]]
    d = d.merge(auto, on="image_id", how="left", validate="one_to_one")
    d["read"] = (d["status"] == "read") & d["magnification_pct"].notna()
    d["error_pct"] = np.where(d["read"], d["magnification_pct"] - d["true_magnification_pct"], np.nan)
    d["readable"] = d["readable"].astype(str).str.lower().isin(["true", "1", "yes"])
    d["tilt"] = d["axis_angle_deg"].map(_tilt_level)
    d["dose_raw"] = d["dose_quanta"].astype(float)
    d["dose_quanta"] = d["dose_raw"].map(lambda q: f"{q:g} quanta")
    reason = d["reason"].fillna("").astype(str).str.strip()
    d["no_reason"] = (d["status"] != "read") & (reason == "")

    def row(condition, level, g):
        ok = g[g.readable]
        bad = g[~g.readable]
        e = ok.loc[ok.read, "error_pct"]
        return {"condition": condition, "level": level, "n_films": len(g), "n_readable": len(ok),
                "n_read": int(ok.read.sum()), "read_fraction": ok.read.mean() if len(ok) else np.nan,
                "mean_error_pct": e.mean() if len(e) else np.nan, "mae_pct": e.abs().mean() if len(e) else np.nan,
                "max_abs_error_pct": e.abs().max() if len(e) else np.nan, "n_unreadable": len(bad),
                "n_unreadable_refused": int((~bad.read).sum()), "n_refused_without_reason": int(g.no_reason.sum())}

    order = {"dose_quanta": d["dose_raw"], "tilt": d["axis_angle_deg"].abs()}  # numeric levels in numeric order
    rows = [row("all", "all", d)]
    for c in CONDITIONS:
        key = order.get(c)
        levels = (d.assign(_k=key).groupby(c)["_k"].min().sort_values().index if key is not None
                  else sorted(d[c].dropna().unique()))
        for level in levels:
            rows.append(row(c, str(level), d[d[c] == level]))
    for kind, g in d[~d.readable].groupby("unreadable_kind", sort=True):
        rows.append(row("unreadable", str(kind), g))
    return pd.DataFrame(rows, columns=CONDITION_COLUMNS)
