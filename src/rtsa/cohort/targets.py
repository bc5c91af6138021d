"""File names and targets of the cohort-statistics stage (workflow/rules/cohort.smk), and the
contracts of its tables (:class:`rtsa.io.Table`)."""

from __future__ import annotations

from rtsa import source
from rtsa.geometry import targets as geometry
from rtsa.io import BOOL, FLOAT, INT, NUMBER, STR, Table

DIR = "results/cohort"
INPUT = geometry.COHORT  # the geometry stage's cohort table (contract in docs/cohort.md)
# one row per result (name: descriptive, shapiro_wilk, welch_t_<test>, anova_<factor>, tukey_<factor>,
# pearson_<predictor>); the columns that do not apply to a result are blank
STATISTICS = Table(f"{DIR}/statistics.tsv", "result of the cohort statistics (descriptive, normality, Welch t, ANOVA, "
                   "Tukey, Pearson) with its sentence", {
    "name": STR, "groups": STR, "statistic": FLOAT, "df1": FLOAT, "df2": FLOAT, "p": FLOAT, "estimate": FLOAT,
    "ci_low": FLOAT, "ci_high": FLOAT, "effect_size": FLOAT, "es_ci_low": FLOAT, "es_ci_high": FLOAT,
    "sentence": STR, "variable": STR, "n": NUMBER, "sd": FLOAT, "min": FLOAT, "max": FLOAT, "mean_a": FLOAT,
    "mean_b": FLOAT, "n_a": NUMBER, "n_b": NUMBER, "effect_size_type": STR, "note": STR})
_TUKEY = {"comparison": STR, "group_a": STR, "group_b": STR, "n_a": INT, "n_b": INT, "mean_a": FLOAT,
          "mean_b": FLOAT, "diff": FLOAT, "ci_low": FLOAT, "ci_high": FLOAT, "p_adj": FLOAT, "significant": BOOL}
TUKEY_INDICATION = Table(f"{DIR}/tukey_indication.tsv", "pair of indications of the ANOVA (Tukey HSD)", _TUKEY)
TUKEY_SURGEON = Table(f"{DIR}/tukey_surgeon.tsv", "pair of surgeons of the ANOVA (Tukey HSD)", _TUKEY)
CORRELATIONS = Table(f"{DIR}/correlations.tsv", "pair of variables of the correlation matrix (Fig. 81)", {
    "var_x": STR, "var_y": STR, "n": INT, "r": FLOAT, "df": INT, "p": FLOAT, "ci_low": FLOAT, "ci_high": FLOAT,
    "significant": BOOL})
FIT_LINES = Table(f"{DIR}/fit_lines.tsv", "point of the outcome's regression line on a Pearson predictor and its "
                  "band (Fig. 80)", {"predictor": STR, "x": FLOAT, "fit": FLOAT, "ci_low": FLOAT, "ci_high": FLOAT})


def statistics_params(config) -> dict:
    """What the statistics job uses of config ``cohort``: all of it but the figures' histogram bin
    (Fig. 73/74 read it, through the figure registry), keys sorted: a change of the bin or of another
    section re-runs the figures, not the statistics; the order of the keys re-runs nothing, except
    the order of the t-tests and ANOVAs, which is the tables' row order (kept, each one's keys sorted)."""
    c = config["cohort"]
    out = source.without(c, "histogram_bin_mm")
    for ordered in ("ttests", "anova"):
        out[ordered] = {name: source.canonical(spec) for name, spec in c[ordered].items()}
    return out


def outputs(config) -> list[str]:
    return [STATISTICS, TUKEY_INDICATION, TUKEY_SURGEON, CORRELATIONS]
