"""Cohort statistics (rtsa.cohort.statistics) on a synthetic cohort table with the contract's columns
(the real one, rtsa.geometry.targets.COHORT, is the geometry stage's output)."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from conftest import make_synthetic_cohort, round_trip
from rtsa.cohort.statistics import STAT_COLUMNS, cohort_statistics
from rtsa.errors import InputDataError
from rtsa.geometry import targets as geometry_targets
from rtsa.stats.groups import welch_comparison


@pytest.fixture()
def cfg(repo_config):
    return copy.deepcopy(repo_config["cohort"])


@pytest.fixture()
def tables(cfg):
    return cohort_statistics(make_synthetic_cohort(), cfg)


def _row(stats, name):
    r = stats[stats["name"] == name]
    assert len(r) == 1, name
    return r.iloc[0]


def test_statistics_table_layout(tables, cfg, tmp_path):
    from rtsa.cohort import targets

    for key, table in (("statistics", targets.STATISTICS), ("tukey_indication", targets.TUKEY_INDICATION),
                       ("tukey_surgeon", targets.TUKEY_SURGEON), ("correlations", targets.CORRELATIONS),
                       ("fit_lines", targets.FIT_LINES)):
        round_trip(table, tables[key], tmp_path)  # the tables are their contracts'
    st = tables["statistics"]
    assert list(st.columns[:13]) == ["name", "groups", "statistic", "df1", "df2", "p", "estimate", "ci_low",
                                     "ci_high", "effect_size", "es_ci_low", "es_ci_high", "sentence"]
    assert list(st.columns) == STAT_COLUMNS
    desc = st[st["name"] == "descriptive"]
    assert desc["variable"].tolist() == cfg["descriptive"]
    assert (st[st["name"] == "shapiro_wilk"]["variable"].tolist()) == cfg["descriptive"]
    assert st["sentence"].notna().all() and (st["sentence"].str.len() > 30).all()
    for name in ["welch_t_sex", "welch_t_side", "welch_t_glenosphere", "anova_indication", "tukey_indication",
                 "anova_surgeon", "tukey_surgeon", "pearson_age_years", "pearson_bmi_kg_m2", "pearson_height_cm",
                 "pearson_weight_kg"]:
        _row(st, name)


def test_descriptives_are_the_cohorts(tables):
    cohort = make_synthetic_cohort()
    r = _row(tables["statistics"][tables["statistics"]["variable"] == "cor_medial_mm"], "descriptive")
    assert r["estimate"] == pytest.approx(cohort["cor_medial_mm"].mean())
    assert r["sd"] == pytest.approx(cohort["cor_medial_mm"].std(ddof=1))
    assert (r["min"], r["max"]) == (pytest.approx(cohort["cor_medial_mm"].min()), pytest.approx(cohort["cor_medial_mm"].max()))


def test_welch_row_is_female_minus_male_with_thesis_sentence(tables, cfg):
    cohort = make_synthetic_cohort()
    r = _row(tables["statistics"], "welch_t_sex")
    f = cohort.loc[cohort.sex == "F", "prolongation_axial_mm"]
    m = cohort.loc[cohort.sex == "M", "prolongation_axial_mm"]
    assert r["groups"] == "F-M"
    assert r["estimate"] == pytest.approx(f.mean() - m.mean())
    assert (r["n_a"], r["n_b"]) == (22, 10)
    assert r["effect_size"] == pytest.approx(2 * r["statistic"] / np.sqrt(r["df1"]))  # cohens_d: t_to_d
    assert r["es_ci_low"] < r["effect_size"] < r["es_ci_high"]
    assert r["ci_low"] < r["estimate"] < r["ci_high"]
    assert r["sentence"].startswith("The Welch Two Sample t-test testing the difference of humerus prolongation by "
                                    "sex (mean in females = ")
    assert f"t({r['df1']:.2f}) = {r['statistic']:.2f}" in r["sentence"]
    assert "suggests that the effect is positive, statistically " in r["sentence"]
    assert "; Cohen's d = " in r["sentence"] and "95% CI [" in r["sentence"]


def test_cohens_d_method_follows_config(cfg):
    cfg["cohens_d"] = "unpooled"
    st = cohort_statistics(make_synthetic_cohort(), cfg)["statistics"]
    r = _row(st, "welch_t_sex")
    cohort = make_synthetic_cohort()
    ref = welch_comparison(cohort.loc[cohort.sex == "F", "prolongation_axial_mm"],
                           cohort.loc[cohort.sex == "M", "prolongation_axial_mm"], 0.05, "unpooled")
    assert r["effect_size"] == pytest.approx(ref["effect_size"])
    assert r["effect_size"] != pytest.approx(2 * r["statistic"] / np.sqrt(r["df1"]))


def test_effect_size_words_follow_config_thresholds(cfg):
    st = cohort_statistics(make_synthetic_cohort(), cfg)["statistics"]
    d = abs(_row(st, "welch_t_sex")["effect_size"])
    cfg["effect_sizes"]["cohens_d"] = [d + 1, d + 2, d + 3]  # everything is "very small" now
    st2 = cohort_statistics(make_synthetic_cohort(), cfg)["statistics"]
    assert ", and very small (difference" in _row(st2, "welch_t_sex")["sentence"]


def test_indication_anova_leaves_out_one_member_groups_as_the_surgeon_anova_does(tables, cfg):
    r = _row(tables["statistics"], "anova_indication")
    assert r["groups"] == "CTA,OA,OCD,PTD,RA"               # PA has one shoulder
    assert (r["n"], r["df1"], r["df2"]) == (31, 4, 26)
    assert f"F(4, 26) = {r['statistic']:.2f}" in r["sentence"]
    assert "a group of one has no within-group variance" in r["sentence"]
    assert "PA (n = 1)" in r["note"]
    tk = tables["tukey_indication"]
    assert len(tk) == 10 and "PA" not in set(tk["group_a"]) | set(tk["group_b"])
    cfg["anova"]["indication"]["min_group_size"] = 1          # below the floor: still no group of one
    st = cohort_statistics(make_synthetic_cohort(), cfg)["statistics"]
    assert _row(st, "anova_indication")["groups"] == "CTA,OA,OCD,PTD,RA"


def test_surgeon_rule_leaves_out_single_case_surgeons(tables):
    r = _row(tables["statistics"], "anova_surgeon")
    assert r["groups"] == "S1,S2,S3,S4"
    assert (r["n"], r["df1"], r["df2"]) == (30, 3, 26)          # the thesis's F(3, 26) over 30 of 32
    assert "S5 (n = 1)" in r["note"] and "S6 (n = 1)" in r["note"]
    tk = tables["tukey_surgeon"]
    assert len(tk) == 6 and not (set(tk["group_a"]) | set(tk["group_b"])) & {"S5", "S6"}
    t = _row(tables["statistics"], "tukey_surgeon")
    assert t["groups"] in set(tk["comparison"])
    assert "Tukey's HSD Test for multiple comparisons found" in t["sentence"]


def test_min_group_size_is_configurable(cfg):
    cfg["anova"]["surgeon"]["min_group_size"] = 7          # only S1 (10) and S2 (9)
    st = cohort_statistics(make_synthetic_cohort(), cfg)["statistics"]
    r = _row(st, "anova_surgeon")
    assert r["groups"] == "S1,S2" and (r["df1"], r["df2"]) == (1, 17)


def test_pearson_rows_and_correlation_matrix(tables, cfg):
    cohort = make_synthetic_cohort()
    r = _row(tables["statistics"], "pearson_age_years")
    assert r["df1"] == 30
    assert r["estimate"] == pytest.approx(np.corrcoef(cohort["age_years"], cohort["prolongation_axial_mm"])[0, 1])
    assert r["sentence"].startswith("Between humerus prolongation and age was a ")
    assert f"R(30) = {r['estimate']:.3f}" in r["sentence"]
    cm = tables["correlations"]
    k = len(cfg["correlation_matrix"])
    assert len(cm) == k * k
    sym = cm.pivot(index="var_x", columns="var_y", values="r")
    np.testing.assert_allclose(sym.to_numpy(), sym.to_numpy().T)
    one = cm[(cm.var_x == "height_cm") & (cm.var_y == "weight_kg")].iloc[0]
    assert one["r"] == pytest.approx(np.corrcoef(cohort["height_cm"], cohort["weight_kg"])[0, 1])
    assert one["significant"] == (one["p"] < 0.05)


def test_single_group_t_test_is_a_row_not_a_crash(cfg):
    cohort = make_synthetic_cohort()
    cohort["glenosphere"] = "concentric"
    cohort.loc[0, "glenosphere"] = "eccentric"
    r = _row(cohort_statistics(cohort, cfg)["statistics"], "welch_t_glenosphere")
    assert np.isnan(r["p"]) and "not tested" in r["sentence"] and r["n_b"] == 1


def test_bad_input_names_file_and_problem(cfg):
    cohort = make_synthetic_cohort().drop(columns=["surgeon"])
    with pytest.raises(InputDataError, match=r"cohort\.tsv: .*surgeon"):
        cohort_statistics(cohort, cfg, path=geometry_targets.COHORT)
    cohort = make_synthetic_cohort()
    cohort["age_years"] = cohort["age_years"].astype(object)
    cohort.loc[3, "age_years"] = "seventy"
    with pytest.raises(InputDataError, match="age_years.*seventy"):
        cohort_statistics(cohort, cfg, path="x.tsv")


def test_config_section_validates(root, repo_config):
    from snakemake.utils import validate
    cfg = copy.deepcopy(repo_config["cohort"])
    validate(cfg, str(root / "config" / "schema" / "cohort.schema.yaml"))
    cfg["cohens_d"] = "hedges"
    with pytest.raises(Exception):
        validate(cfg, str(root / "config" / "schema" / "cohort.schema.yaml"))
    bad = copy.deepcopy(repo_config["cohort"])
    bad["anova"]["surgeon"]["min_shoulders"] = 2
    with pytest.raises(Exception):
        validate(bad, str(root / "config" / "schema" / "cohort.schema.yaml"))


def test_missing_group_values_are_left_out_not_fatal(cfg):
    cohort = make_synthetic_cohort()
    cohort.loc[[0, 1], "sex"] = None
    cohort.loc[2, "surgeon"] = None
    st = cohort_statistics(cohort, cfg)["statistics"]
    r = _row(st, "welch_t_sex")
    assert r["n"] == 30
    assert _row(st, "anova_surgeon")["n"] <= 30
