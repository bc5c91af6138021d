"""Cohort statistics of the change in musculoskeletal geometry (thesis 4.7, 5.2, Fig. 73-81).

Input: the geometry stage's ``results/geometry/cohort.tsv`` (one row per included shoulder;
columns as :func:`rtsa.geometry.pipeline.cohort_tables` writes them, docs/cohort.md). Output tables:

* ``statistics``: one row per result, columns :data:`STAT_COLUMNS`. ``name`` is the kind of
  result (descriptive, shapiro_wilk, welch_t_<test>, anova_<factor>, tukey_<factor>,
  pearson_<predictor>), ``variable`` the analysed column, ``groups`` the groups entering
  the test (a-b for a t-test, comma separated for an ANOVA), ``sentence`` the thesis-style text.
* ``tukey_<factor>``: every pair of the groups entering that ANOVA.
* ``correlations``: long matrix (var_x, var_y, n, r, p, CI) over the configured variables.
* ``fit_lines``: the regression line + 95 % band of the outcome on each Pearson predictor.

Every threshold (alpha, Cohen's d and r words, which groups enter an ANOVA) comes from the
``cohort`` section of the config and is echoed in the sentences or the ``note`` column.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from rtsa.cohort import targets
from rtsa.errors import InputDataError
from rtsa.stats import (describe, line_band, one_way_anova, pearson, select_groups, shapiro_wilk, tukey_hsd,
                        welch_comparison)
from rtsa.stats import sentences as s

# the tables' columns, as their contracts declare them (rtsa.cohort.targets)
STAT_COLUMNS = targets.STATISTICS.columns
TUKEY_COLUMNS = targets.TUKEY_INDICATION.columns
CORR_COLUMNS = targets.CORRELATIONS.columns

# column -> (words in sentences, axis label with unit)
VARIABLES = {
    "cor_medial_mm": ("medial shift of COR", "COR shift, medial [mm]"),
    "cor_inferior_mm": ("inferior shift of COR", "COR shift, inferior [mm]"),
    "prolongation_axial_mm": ("humerus prolongation", "Humerus prolongation [mm]"),
    "prolongation_lateral_mm": ("lateral shift of the humerus", "Humerus lateral shift [mm]"),
    "prolongation_total_mm": ("total prolongation of the humerus", "Humerus total prolongation [mm]"),
    "change_medial_mm": ("medial change in musculoskeletal geometry", "Change, medial [mm]"),
    "change_inferior_mm": ("inferior change in musculoskeletal geometry", "Change, inferior [mm]"),
    "change_total_mm": ("total change in musculoskeletal geometry", "Total change [mm]"),
    "age_years": ("age", "Age [years]"),
    "height_cm": ("height", "Height [cm]"),
    "weight_kg": ("weight", "Weight [kg]"),
    "bmi_kg_m2": ("BMI", "BMI [kg/m²]"),
}
SHORT_LABELS = {
    "cor_medial_mm": "COR medial", "cor_inferior_mm": "COR inferior", "prolongation_axial_mm": "Prolongation",
    "prolongation_lateral_mm": "Lateral shift", "prolongation_total_mm": "Total prolongation",
    "change_medial_mm": "Change medial", "change_inferior_mm": "Change inferior",
    "change_total_mm": "Total change", "age_years": "Age", "height_cm": "Height", "weight_kg": "Weight",
    "bmi_kg_m2": "BMI",
}
GROUP_WORDS = {
    "sex": {"F": "females", "M": "males"},
    "side": {"L": "left group", "R": "right group"},
    "glenosphere": {"concentric": "concentric group", "eccentric": "eccentric group"},
}
FACTOR_WORDS = {"sex": "sex", "side": "the operated side", "glenosphere": "eccentricity of the glenosphere",
                "indication": "indication", "surgeon": "surgeon"}
KEY_COLUMNS = ["shoulder_id"]
# the smallest group an ANOVA admits, whatever cohort.anova.<factor>.min_group_size says: a group of one
# has no within-group variance (it adds a mean but no residual df), so both ANOVAs leave such groups out
MIN_GROUP_SIZE = 2


def label(column: str) -> str:
    return VARIABLES.get(column, (column.replace("_", " "), column))[0]


def axis_label(column: str) -> str:
    return VARIABLES.get(column, (column, column.replace("_", " ")))[1]


def check_cohort(cohort: pd.DataFrame, cfg: dict, path=None) -> pd.DataFrame:
    """The columns the configured analyses need, numeric where they must be; InputDataError else."""
    needed = set(KEY_COLUMNS) | {cfg["outcome"]} | set(cfg["descriptive"]) | set(cfg["pearson"])
    needed |= set(cfg["correlation_matrix"])
    needed |= {t["column"] for t in cfg["ttests"].values()} | {a["column"] for a in cfg["anova"].values()}
    missing = sorted(needed - set(cohort.columns))
    if missing:
        raise InputDataError(path, f"cohort table lacks column(s): {', '.join(missing)}")
    if len(cohort) < 3:
        raise InputDataError(path, f"cohort table has {len(cohort)} shoulder(s); the statistics need at least 3")
    if cohort["shoulder_id"].duplicated().any():
        dup = cohort.loc[cohort["shoulder_id"].duplicated(), "shoulder_id"].astype(str).tolist()
        raise InputDataError(path, f"duplicate shoulder_id(s): {', '.join(dup[:5])}")
    out = cohort.copy()
    numeric = {cfg["outcome"], *cfg["descriptive"], *cfg["pearson"], *cfg["correlation_matrix"]}
    for col in sorted(numeric):
        values = pd.to_numeric(out[col], errors="coerce")
        bad = values.isna() & out[col].notna()
        if bad.any():
            raise InputDataError(path, f"column {col} has non-numeric value(s) "
                                       f"{', '.join(map(str, out.loc[bad, col].head(3)))}")
        out[col] = values
    for spec in [*cfg["ttests"].values(), *cfg["anova"].values()]:
        out[spec["column"]] = out[spec["column"]].astype("string")
    return out


def _mm(x: float) -> str:
    return f"{s.num(x, 1)} mm"


def descriptive_rows(cohort: pd.DataFrame, variables: list[str], alpha: float) -> list[dict]:
    rows = []
    for col in variables:
        d = describe(cohort[col])
        unit_free = col.endswith("_mm")
        fmt = _mm if unit_free else (lambda v: s.num(v, 1))
        if d["n"] < 2:  # no mean of nothing, no SD of one value
            rows.append({"name": "descriptive", "groups": "all", "variable": col, "n": d["n"],
                         "estimate": d["estimate"], "min": d["min"], "max": d["max"],
                         "sentence": f"The average {label(col)} was not computable: {d['n']} value(s)"
                                     + (f" ({fmt(d['estimate'])})." if d["n"] else ".")})
            continue
        rows.append({
            "name": "descriptive", "groups": "all", "variable": col, "n": d["n"], "estimate": d["estimate"],
            "sd": d["sd"], "min": d["min"], "max": d["max"],
            "sentence": f"The average {label(col)} was {fmt(d['estimate'])} (standard deviation {fmt(d['sd'])}, "
                        f"range {fmt(d['min'])} to {fmt(d['max'])}, n = {d['n']}).",
        })
    for col in variables:
        sw = shapiro_wilk(cohort[col])
        rows.append({
            "name": "shapiro_wilk", "groups": "all", "variable": col, "n": sw["n"], "statistic": sw["statistic"],
            "p": sw["p"],
            "sentence": f"Among patients, the {label(col)} {s.normality(sw, alpha, 5)}.",
        })
    return rows


def welch_row(cohort: pd.DataFrame, key: str, spec: dict, outcome: str, cfg: dict) -> dict:
    alpha = cfg["alpha"]
    col = spec["column"]
    a_name, b_name = (str(g) for g in spec["groups"])
    a = cohort.loc[(cohort[col] == a_name).fillna(False).astype(bool), outcome].dropna()
    b = cohort.loc[(cohort[col] == b_name).fillna(False).astype(bool), outcome].dropna()
    words = GROUP_WORDS.get(key, {})
    wa, wb = words.get(a_name, f"group {a_name}"), words.get(b_name, f"group {b_name}")
    base = {"name": f"welch_t_{key}", "groups": f"{a_name}-{b_name}", "variable": outcome,
            "n": int(a.size + b.size), "n_a": int(a.size), "n_b": int(b.size)}
    why = s.two_group_problem(a, b, (f"the {wa}", f"the {wb}"))
    if why:  # a row that says why, no t (not +-inf) and no words of its size
        return {**base, "mean_a": a.mean() if a.size else np.nan, "mean_b": b.mean() if b.size else np.nan,
                "note": f"not computable: {why}",
                "sentence": f"The Welch t-test of {label(outcome)} by {FACTOR_WORDS.get(key, key)} was not tested, "
                            f"not computable: {why}."}
    r = welch_comparison(a, b, alpha, cfg["cohens_d"])
    size = s.magnitude(r["effect_size"], cfg["effect_sizes"]["cohens_d"])
    level = int(round(100 * (1 - alpha)))
    caution = s.small_df_caution(r["df"], cfg["effect_sizes"]["min_df"], "cohort.effect_sizes.min_df")
    sentence = (
        f"The Welch Two Sample t-test testing the difference of {label(outcome)} by {FACTOR_WORDS.get(key, key)} "
        f"(mean in {wa} = {s.num(r['mean_a'])}, mean in {wb} = {s.num(r['mean_b'])}) suggests that the effect is "
        f"{s.direction(r['estimate'])}, {s.significance_at(r['p'], alpha)}, and {size} "
        f"(difference = {s.num(r['estimate'])}, {s.ci(r['ci_low'], r['ci_high'], level=level)}, "
        f"t({s.num(r['df'])}) = {s.num(r['statistic'])}, {s.pval(r['p'])}; Cohen's d = {s.num(r['effect_size'])}, "
        f"{s.ci(r['es_ci_low'], r['es_ci_high'], level=level)}{caution})."
    )
    return {**base, "statistic": r["statistic"], "df1": r["df"], "p": r["p"], "estimate": r["estimate"],
            "ci_low": r["ci_low"], "ci_high": r["ci_high"], "effect_size": r["effect_size"],
            "es_ci_low": r["es_ci_low"], "es_ci_high": r["es_ci_high"], "mean_a": r["mean_a"],
            "mean_b": r["mean_b"], "effect_size_type": r["effect_size_type"], "sentence": sentence}


def anova_rows(cohort: pd.DataFrame, key: str, spec: dict, outcome: str, alpha: float,
               min_df: float) -> tuple[list[dict], pd.DataFrame]:
    """ANOVA row + Tukey summary row, and the Tukey table, over the groups the rule admits."""
    col = spec["column"]
    data = cohort[[outcome, col]].dropna()
    min_size = max(int(spec["min_group_size"]), MIN_GROUP_SIZE)
    kept, left = select_groups(data, col, min_size, spec["order"])
    why_left = ("a group of one has no within-group variance" if min_size == MIN_GROUP_SIZE
                else f"cohort.anova.{key}.min_group_size = {min_size}")
    left_list = ", ".join(f"{g} (n = {n})" for g, n in left)
    note = f"groups with fewer than {min_size} shoulders left out ({why_left}): {left_list}" if left else ""
    data = data[data[col].isin(kept)]
    what = FACTOR_WORDS.get(key, key)
    base = {"variable": outcome, "groups": ",".join(kept), "n": int(len(data)), "note": note}
    why = s.groups_problem(data[outcome], data[col])
    if why:
        row = {**base, "name": f"anova_{key}", "note": "; ".join(filter(None, (note, f"not computable: {why}"))),
               "sentence": f"The effect of {what} on {label(outcome)} was not tested, not computable: {why} "
                           f"({len(kept)} group(s) with {len(data)} shoulder(s) after the inclusion rule)."}
        return [row], pd.DataFrame(columns=TUKEY_COLUMNS)
    a = one_way_anova(data, outcome, col, alpha)
    sig = a["p"] < alpha
    left_words = f" Left out of the test ({why_left}): {left_list}." if left else ""
    caution = s.small_df_caution(a["df2"], min_df, "cohort.effect_sizes.min_df", "eta2")
    rows = [{**base, "name": f"anova_{key}", "statistic": a["statistic"], "df1": a["df1"], "df2": a["df2"],
             "p": a["p"], "effect_size": a["effect_size"], "es_ci_low": a["es_ci_low"],
             "es_ci_high": a["es_ci_high"], "effect_size_type": a["effect_size_type"],
             "sentence": f"A one-way ANOVA was performed to compare the effect of {what} on {label(outcome)} "
                         f"({len(kept)} groups, {len(data)} shoulders). It was revealed that there was "
                         f"{'a' if sig else 'not a'} statistically significant difference at alpha = {alpha:g} in "
                         f"{label(outcome)} between at least two groups (F({s.num(a['df1'], 0)}, "
                         f"{s.num(a['df2'], 0)}) = {s.num(a['statistic'])}, {s.pval(a['p'])}; eta2 = "
                         f"{s.num(a['effect_size'])}{caution}).{left_words}"}]
    tk = tukey_hsd(data, outcome, col, alpha, kept)
    level = int(round(100 * (1 - alpha)))
    significant = tk[tk["significant"]]
    if significant.empty:
        top = tk.loc[tk["diff"].abs().idxmax()]
        summary = (f"Tukey's HSD Test for multiple comparisons found that the mean value of {label(outcome)} was not "
                   f"significantly different at alpha = {alpha:g} between any of two groups (the highest difference was observed "
                   f"between {top['group_a']} and {top['group_b']} groups, {s.pval(top['p_adj'])}, "
                   f"{level}% C.I. = [{s.num(top['ci_low'])}, {s.num(top['ci_high'])}]).")
        shown = top
    else:
        parts = [f"{r.group_a} and {r.group_b} ({s.pval(r.p_adj)}, {level}% C.I. = [{s.num(r.ci_low)}, "
                 f"{s.num(r.ci_high)}])" for r in significant.itertuples()]
        summary = (f"Tukey's HSD Test for multiple comparisons found that the mean value of {label(outcome)} was "
                   f"significantly different at alpha = {alpha:g} between " + "; between ".join(parts) + ".")
        shown = significant.loc[significant["p_adj"].idxmin()]
    tukey_note = note
    if not sig and not significant.empty:  # a post-hoc pair is read only after a significant omnibus test
        unread = (f"the omnibus ANOVA was not significant ({s.pval(a['p'])}, not below alpha = {alpha:g}), so these "
                  f"post-hoc pairs are not interpreted")
        summary += f" However, {unread}."
        tukey_note = "; ".join(filter(None, (note, unread)))
    rows.append({**base, "note": tukey_note, "name": f"tukey_{key}", "groups": shown["comparison"],
                 "estimate": shown["diff"],
                 "ci_low": shown["ci_low"], "ci_high": shown["ci_high"], "p": shown["p_adj"],
                 "mean_a": shown["mean_a"], "mean_b": shown["mean_b"], "n_a": shown["n_a"], "n_b": shown["n_b"],
                 "sentence": summary})
    return rows, tk


def pearson_rows(cohort: pd.DataFrame, outcome: str, predictors: list[str], cfg: dict) -> list[dict]:
    alpha = cfg["alpha"]
    rows = []
    for var in predictors:
        r = pearson(cohort[var], cohort[outcome], alpha)
        why = s.constant_predictor(cohort[var], cohort[outcome], (label(var), label(outcome)))
        if why:  # no r, so no t (not +-inf) and no words of its size
            rows.append({
                "name": f"pearson_{var}", "groups": f"{outcome}~{var}", "variable": outcome, "n": r["n"],
                "df1": r["df"], "effect_size_type": "pearson_r",
                "sentence": f"The correlation between {label(outcome)} and {label(var)} was not tested, not computable: "
                            f"{why}.",
            })
            continue
        t = r["estimate"] * math.sqrt(r["df"] / (1 - r["estimate"] ** 2)) if abs(r["estimate"]) < 1 else math.inf
        size = s.magnitude(r["estimate"], cfg["effect_sizes"]["r"], ("very small", "small", "moderate", "large"))
        caution = s.small_df_caution(r["df"], cfg["effect_sizes"]["min_df"], "cohort.effect_sizes.min_df", "r")
        rows.append({
            "name": f"pearson_{var}", "groups": f"{outcome}~{var}", "variable": outcome, "n": r["n"],
            "statistic": t, "df1": r["df"], "p": r["p"], "estimate": r["estimate"], "ci_low": r["ci_low"],
            "ci_high": r["ci_high"], "effect_size": r["estimate"], "es_ci_low": r["ci_low"],
            "es_ci_high": r["ci_high"], "effect_size_type": "pearson_r",
            "sentence": f"Between {label(outcome)} and {label(var)} was a {s.direction(r['estimate'])} correlation, "
                        f"R({r['df']}) = {s.num(r['estimate'], 3)}, {s.ci(r['ci_low'], r['ci_high'], level=int(round(100 * (1 - alpha))))}, "
                        f"{s.pval(r['p'])} ({size}, {s.significance_at(r['p'], alpha)}{caution}).",
        })
    return rows


def correlation_matrix(cohort: pd.DataFrame, variables: list[str], alpha: float) -> pd.DataFrame:
    rows = []
    for x in variables:
        for y in variables:
            if x == y:
                n = int(cohort[x].notna().sum())
                rows.append({"var_x": x, "var_y": y, "n": n, "r": 1.0, "df": n - 2, "p": 0.0, "ci_low": 1.0,
                             "ci_high": 1.0, "significant": True})
                continue
            r = pearson(cohort[x], cohort[y], alpha)
            rows.append({"var_x": x, "var_y": y, "n": r["n"], "r": r["estimate"], "df": r["df"], "p": r["p"],
                         "ci_low": r["ci_low"], "ci_high": r["ci_high"], "significant": bool(r["p"] < alpha)})
    return pd.DataFrame(rows, columns=CORR_COLUMNS)


def fit_lines(cohort: pd.DataFrame, outcome: str, predictors: list[str], alpha: float, points: int = 60) -> pd.DataFrame:
    out = []
    for var in predictors:
        if s.constant_predictor(cohort[var], cohort[outcome], (var, outcome)):
            continue  # no line through a constant predictor (its correlation is not computable)
        d = cohort[[var, outcome]].dropna()
        x = d[var].to_numpy(float)
        band = line_band(x, d[outcome].to_numpy(float), np.linspace(x.min(), x.max(), points), alpha)
        band.insert(0, "predictor", var)
        out.append(band)
    return pd.concat(out, ignore_index=True) if out else pd.DataFrame(columns=targets.FIT_LINES.columns)


def cohort_statistics(cohort: pd.DataFrame, cfg: dict, path=None) -> dict[str, pd.DataFrame]:
    """All tables of the stage: statistics, tukey_<factor> per ANOVA, correlations, fit_lines."""
    data = check_cohort(cohort, cfg, path)
    alpha = float(cfg["alpha"])
    outcome = cfg["outcome"]
    rows = descriptive_rows(data, cfg["descriptive"], alpha)
    for key, spec in cfg["ttests"].items():
        rows.append(welch_row(data, key, spec, outcome, cfg))
    tables = {}
    for key, spec in cfg["anova"].items():
        r, tk = anova_rows(data, key, spec, outcome, alpha, cfg["effect_sizes"]["min_df"])
        rows.extend(r)
        tables[f"tukey_{key}"] = tk.reindex(columns=TUKEY_COLUMNS)
    rows.extend(pearson_rows(data, outcome, cfg["pearson"], cfg))
    tables["statistics"] = pd.DataFrame(rows).reindex(columns=STAT_COLUMNS)
    tables["correlations"] = correlation_matrix(data, cfg["correlation_matrix"], alpha)
    tables["fit_lines"] = fit_lines(data, outcome, cfg["pearson"], alpha)
    return tables
