"""Small or degenerate samples in the cohort and magnification statistics: an empty, singleton or
constant group gives a row whose sentence says "not computable: <reason>" (no inf, no NA); an effect
size at small df carries a caution naming its config key; both chapters word significance alike."""

from __future__ import annotations

import copy

import numpy as np
import pandas as pd
import pytest

from conftest import load_config, make_synthetic_cohort
from rtsa.cohort.statistics import anova_rows, cohort_statistics, descriptive_rows, pearson_rows, welch_row
from rtsa.magnification.statistics import study_statistics
from rtsa.stats import sentences as s

OUTCOME = "prolongation_axial_mm"


@pytest.fixture()
def cfg():
    return copy.deepcopy(load_config()["cohort"])


def _cohort(sex, outcome, **extra) -> pd.DataFrame:
    return pd.DataFrame({"sex": pd.Series(sex, dtype="string"), OUTCOME: np.asarray(outcome, dtype=float), **extra})


def _clean(sentence: str) -> None:
    assert "inf" not in sentence and "NA" not in sentence.replace("NA ", "").split("(")[0], sentence


@pytest.mark.parametrize("sex, outcome, why", [
    (["F", "F", "F"], [10.0, 11.0, 12.0], "3 value(s) in the females, 0 in the males"),  # an empty group
    (["F", "F", "M"], [10.0, 11.0, 12.0], "2 value(s) in the females, 1 in the males"),  # a singleton
    (["F", "F", "M", "M"], [10.0, 10.0, 12.0, 12.0], "no variation within"),     # constant groups: t = inf
])
def test_a_t_test_that_cannot_be_computed_says_why(cfg, sex, outcome, why):
    row = welch_row(_cohort(sex, outcome), "sex", cfg["ttests"]["sex"], OUTCOME, cfg)
    assert "not computable: " in row["sentence"] and why in row["sentence"], row["sentence"]
    assert "statistic" not in row and row["note"].startswith("not computable")
    _clean(row["sentence"])


def test_a_t_test_at_small_df_carries_a_caution(cfg):
    small = welch_row(_cohort(["F", "F", "M", "M"], [10.0, 11.5, 14.0, 16.5]), "sex", cfg["ttests"]["sex"],
                      OUTCOME, cfg)
    assert small["df1"] < 10 and "caution: df = " in small["sentence"]
    assert "cohort.effect_sizes.min_df" in small["sentence"] and "Hedges' J" in small["sentence"]
    rng = np.random.default_rng(3)
    big = welch_row(_cohort(["F"] * 12 + ["M"] * 12, rng.normal(12, 2, 24)), "sex", cfg["ttests"]["sex"],
                    OUTCOME, cfg)
    assert big["df1"] >= 10 and "caution" not in big["sentence"]
    cfg["effect_sizes"]["min_df"] = 100.0  # the threshold is the config's
    assert "caution: df = " in welch_row(_cohort(["F"] * 12 + ["M"] * 12, rng.normal(12, 2, 24)), "sex",
                                         cfg["ttests"]["sex"], OUTCOME, cfg)["sentence"]


def test_the_caution_states_the_bias_of_d():
    assert s.small_df_caution(12.0, 10, "k") == ""
    words = s.small_df_caution(2.0, 10, "k")
    assert "df = 2.00 is below 10 (k)" in words and "by about 75 %" in words  # 1 / (1 - 3/7) - 1
    for df in (1.0, 0.5):  # J = 1 - 3 / (4 df - 1) <= 0: the bias has no bound
        assert "more than twofold" in s.small_df_caution(df, 10, "k")


@pytest.mark.parametrize("groups, outcome, why", [
    (["CTA"] * 4, [10.0, 11.0, 12.0, 13.0], "1 group(s)"),                              # one group
    (["CTA", "OA", "RA"], [10.0, 11.0, 12.0], "0 group(s)"),         # singletons: each left out, none remains
    (["CTA", "CTA", "OA", "OA"], [10.0, 10.0, 12.0, 12.0], "no variation within the groups"),  # F = inf
])
def test_an_anova_that_cannot_be_computed_says_why_and_has_no_tukey(groups, outcome, why):
    data = pd.DataFrame({"indication": pd.Series(groups, dtype="string"), OUTCOME: outcome})
    spec = {"column": "indication", "min_group_size": 1, "order": []}
    rows, tukey = anova_rows(data, "indication", spec, OUTCOME, 0.05, 10)
    assert len(rows) == 1 and "not computable: " in rows[0]["sentence"] and why in rows[0]["sentence"]
    assert tukey.empty and "statistic" not in rows[0]
    _clean(rows[0]["sentence"])


def test_an_anova_at_small_residual_df_carries_a_caution():
    data = pd.DataFrame({"indication": pd.Series(["CTA", "CTA", "OA", "OA", "OA", "RA"], dtype="string"),
                         OUTCOME: [10.0, 11.0, 14.0, 15.5, 13.0, 12.0]})
    spec = {"column": "indication", "min_group_size": 2, "order": []}
    rows, tukey = anova_rows(data, "indication", spec, OUTCOME, 0.05, 10)
    assert "caution: df = 3.00" in rows[0]["sentence"] and "at alpha = 0.05" in rows[0]["sentence"]
    assert len(tukey) == 1 and "at alpha = 0.05" in rows[1]["sentence"]


def test_a_group_of_one_is_left_out_with_its_reason_whatever_the_configured_minimum():
    data = pd.DataFrame({"indication": pd.Series(["CTA"] * 3 + ["OA"] * 3 + ["RA"], dtype="string"),
                         OUTCOME: [10.0, 11.0, 12.5, 14.0, 15.5, 13.0, 30.0]})
    for minimum in (1, 2):
        spec = {"column": "indication", "min_group_size": minimum, "order": []}
        rows, tukey = anova_rows(data, "indication", spec, OUTCOME, 0.05, 10)
        assert rows[0]["groups"] == "CTA,OA" and rows[0]["df2"] == 4
        assert "Left out of the test (a group of one has no within-group variance): RA (n = 1)." in rows[0]["sentence"]
        assert "RA (n = 1)" in rows[0]["note"] and set(tukey["comparison"]) == {"OA-CTA"}
    spec = {"column": "indication", "min_group_size": 4, "order": []}   # a stricter configured rule names its key
    rows, _ = anova_rows(pd.concat([data] * 2, ignore_index=True), "indication", spec, OUTCOME, 0.05, 10)
    assert "(cohort.anova.indication.min_group_size = 4): RA (n = 2)" in rows[0]["sentence"]


def _six_groups(spread: float) -> pd.DataFrame:
    """Six groups of three (-1, 0, +1 around their means); the outer two at -spread and +spread."""
    means = {"A": -spread, "B": 0.0, "C": 0.0, "D": 0.0, "E": 0.0, "F": spread}
    return pd.DataFrame({"indication": pd.Series([g for g in means for _ in range(3)], dtype="string"),
                         OUTCOME: [m + e for m in means.values() for e in (-1.0, 0.0, 1.0)]})


def test_a_significant_tukey_pair_after_a_non_significant_anova_is_not_interpreted():
    spec = {"column": "indication", "min_group_size": 2, "order": []}
    rows, tukey = anova_rows(_six_groups(1.5), "indication", spec, OUTCOME, 0.05, 10)
    anova, pairs = rows
    assert anova["p"] >= 0.05 and tukey["significant"].any()           # F misses what the widest pair shows
    assert "significantly different at alpha = 0.05 between F and A" in pairs["sentence"]
    assert pairs["sentence"].endswith("so these post-hoc pairs are not interpreted.")
    assert f"{s.pval(anova['p'])}, not below alpha = 0.05" in pairs["note"]
    rows, tukey = anova_rows(_six_groups(2.5), "indication", spec, OUTCOME, 0.05, 10)   # significant omnibus
    assert rows[0]["p"] < 0.05 and tukey["significant"].any()
    assert "not interpreted" not in rows[1]["sentence"] and "not interpreted" not in str(rows[1]["note"])


@pytest.mark.parametrize("ages, why", [([70.0] * 4, "age is constant"), ([70.0, 71.0, np.nan, np.nan],
                                                                          "fewer than 3 values (2)")])
def test_a_correlation_that_cannot_be_computed_says_why(cfg, ages, why):
    cohort = pd.DataFrame({"age_years": ages, OUTCOME: [10.0, 12.0, 15.0, 11.0]})
    row = pearson_rows(cohort, OUTCOME, ["age_years"], cfg)[0]
    assert f"not computable: {why}" in row["sentence"] and "statistic" not in row


def test_descriptives_of_one_or_no_value_are_not_computable():
    rows = descriptive_rows(pd.DataFrame({OUTCOME: [12.5], "cor_medial_mm": [np.nan]}), [OUTCOME, "cor_medial_mm"],
                            0.05)
    words = {r["variable"]: r["sentence"] for r in rows if r["name"] == "descriptive"}
    assert words[OUTCOME] == "The average humerus prolongation was not computable: 1 value(s) (12.5 mm)."
    assert words["cor_medial_mm"] == "The average medial shift of COR was not computable: 0 value(s)."


def test_a_four_shoulder_cohort_with_constant_columns_gives_every_row(cfg):
    """The whole chapter on four shoulders, one glenosphere, one age, four surgeons: every row there,
    nothing infinite, each untestable analysis saying why."""
    cohort = make_synthetic_cohort(n=4).assign(glenosphere="concentric", age_years=70.0,
                                               surgeon=["S1", "S2", "S3", "S4"])
    tables = cohort_statistics(cohort, cfg)
    st = tables["statistics"]
    assert not np.isinf(st[["statistic", "estimate", "effect_size"]].astype(float).to_numpy()).any()
    by = st.set_index("name")["sentence"]
    assert "not computable: 4 value(s) in the concentric group, 0 in the eccentric group" in by["welch_t_glenosphere"]
    assert "not computable" in by["anova_surgeon"] and "not computable: age is constant" in by["pearson_age_years"]
    assert tables["tukey_surgeon"].empty
    for sentence in st["sentence"]:
        assert "= NA" not in sentence and "R(2) = NA" not in sentence, sentence


def test_one_significance_wording_across_the_chapters(cfg):
    rng = np.random.default_rng(5)
    n = 24
    mag = pd.DataFrame({"image_id": [f"R{i}" for i in range(n)], "patient_id": [f"P{i}" for i in range(n)],
                        "sex": ["F", "M"] * (n // 2), "age": rng.uniform(50, 80, n),
                        "height_cm": rng.uniform(150, 190, n), "weight_kg": rng.uniform(50, 110, n),
                        "diameter_mm": 40.0, "magnification_pct": rng.normal(12, 2, n)})
    table, _ = study_statistics(mag, 0.05, 10)
    cohort = cohort_statistics(make_synthetic_cohort(), cfg)["statistics"]
    for sentences in (table.set_index("name")["sentence"], cohort.set_index("name")["sentence"]):
        tests = [v for k, v in sentences.items() if str(k).startswith(("welch_t", "pearson"))]
        assert tests and all("statistically significant at alpha = 0.05" in v
                             or "statistically not significant at alpha = 0.05" in v for v in tests), tests


def test_the_magnification_t_test_of_one_sex_is_not_computable():
    mag = pd.DataFrame({"image_id": list("abcd"), "patient_id": list("abcd"), "sex": list("FFFM"), "age": 70.0,
                        "height_cm": [160.0, 170.0, 175.0, 180.0], "weight_kg": [60.0, 70.0, 80.0, 75.0],
                        "diameter_mm": 40.0, "magnification_pct": [10.0, 12.0, 13.0, 15.0]})
    table, _ = study_statistics(mag, 0.05, 10)
    row = table[table["name"] == "welch_t_sex"].iloc[0]
    assert "not computable: 1 value(s) in male patients, 3 in female patients" in row["sentence"] and pd.isna(row["statistic"])


def test_fig80_of_a_constant_predictor_says_not_computable(cfg, tmp_path):
    import matplotlib

    from rtsa.figures import cohort as figures

    cohort = make_synthetic_cohort(n=6).assign(age_years=70.0)
    tables = cohort_statistics(cohort, cfg)
    assert "age_years" not in set(tables["fit_lines"]["predictor"])  # no line through a constant
    texts = []
    real_text = matplotlib.axes.Axes.text

    def spy(self, x, y, words, *args, **kwargs):
        texts.append(str(words))
        return real_text(self, x, y, words, *args, **kwargs)

    matplotlib.axes.Axes.text = spy
    try:
        files = figures.fig80_pearson(cohort, tables["statistics"], tables["fit_lines"], stem=tmp_path / "fig80",
                                      style=load_config()["figures"])
    finally:
        matplotlib.axes.Axes.text = real_text
    assert any(str(f).endswith(".png") for f in files)
    assert "not computable: age is constant" in texts and not any("nan" in t for t in texts)
