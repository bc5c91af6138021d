"""The group statistics of the cohort stage (rtsa.stats.groups) against values that R and its
`effectsize` / `report` packages published for public data sets. Each reference names its source.

Data (typed from R's `datasets` package; a typo would break the reference values below):
mtcars (Henderson & Velleman 1981), PlantGrowth (Dobson 1983).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from rtsa.stats import groups as g
from rtsa.stats import sentences as s
from rtsa.stats.inference import pearson, shapiro_wilk

R_LEVEL = 0.95  # the confidence level of the R references (their default)

MTCARS_MPG = [21.0, 21.0, 22.8, 21.4, 18.7, 18.1, 14.3, 24.4, 22.8, 19.2, 17.8, 16.4, 17.3, 15.2, 10.4, 10.4,
              14.7, 32.4, 30.4, 33.9, 21.5, 15.5, 15.2, 13.3, 19.2, 27.3, 26.0, 30.4, 15.8, 19.7, 15.0, 21.4]
MTCARS_CYL = [6, 6, 4, 6, 8, 6, 8, 4, 4, 6, 6, 8, 8, 8, 8, 8, 8, 4, 4, 4, 4, 8, 8, 8, 8, 4, 4, 4, 8, 6, 8, 4]
MTCARS_WT = [2.620, 2.875, 2.320, 3.215, 3.440, 3.460, 3.570, 3.190, 3.150, 3.440, 3.440, 4.070, 3.730, 3.780,
             5.250, 5.424, 5.345, 2.200, 1.615, 1.835, 2.465, 3.520, 3.435, 3.840, 3.845, 1.935, 2.140, 1.513,
             3.170, 2.770, 3.570, 2.780]
MTCARS_AM = [1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 1]
PLANT_CTRL = [4.17, 5.58, 5.18, 6.11, 4.50, 4.61, 5.17, 4.53, 5.33, 5.14]
PLANT_TRT1 = [4.81, 4.17, 4.41, 3.59, 5.87, 3.83, 6.03, 4.89, 4.32, 4.69]
PLANT_TRT2 = [6.31, 5.12, 5.54, 5.50, 5.37, 5.29, 4.92, 6.15, 5.80, 5.26]


def _wt_by_am():
    wt, am = np.array(MTCARS_WT), np.array(MTCARS_AM)
    return wt[am == 0], wt[am == 1]


def _assert_tukey_rows(tk, expected, *, diff_tol: float, ci_tol: float, p_tol: float) -> None:
    """Each Tukey row against R's (diff, lwr, upr, p adj), to the printed digits of the reference."""
    for row, (diff, lo, hi, p) in zip(tk.itertuples(), expected):
        assert row.diff == pytest.approx(diff, abs=diff_tol)
        assert row.ci_low == pytest.approx(lo, abs=ci_tol)
        assert row.ci_high == pytest.approx(hi, abs=ci_tol)
        assert row.p_adj == pytest.approx(p, abs=p_tol)


def test_t_to_d_matches_effectsize():
    # easystats/effectsize tests/testthat/test-convert_statistic.R, test "d":
    #   t_to_d(4, 68): d = 0.970, CI_low = 0.464, CI_high = 1.469
    res = g.t_to_d(4, 68, R_LEVEL)
    assert res["d"] == pytest.approx(0.970, abs=5e-4)
    assert res["ci_low"] == pytest.approx(0.464, abs=5e-4)
    assert res["ci_high"] == pytest.approx(1.469, abs=5e-4)


def test_cohens_d_matches_effectsize_on_mtcars():
    # easystats/effectsize tests/testthat/test-cohens_d.R:
    #   cohens_d(wt ~ am, data = mtcars, pooled_sd = TRUE):  1.892 [1.030, 2.732]
    #   cohens_d(wt ~ am, data = mtcars, pooled_sd = FALSE): 1.934 [1.075151, 2.772516]
    a, b = _wt_by_am()
    pooled = g.cohens_d(a, b, pooled_sd=True, level=R_LEVEL)
    # (the pooled values are printed to 3 digits and checked there with tolerance 0.001)
    assert pooled["d"] == pytest.approx(1.892, abs=1e-3)
    assert pooled["ci_low"] == pytest.approx(1.030, abs=1e-3)
    assert pooled["ci_high"] == pytest.approx(2.732, abs=1e-3)
    unpooled = g.cohens_d(a, b, pooled_sd=False, level=R_LEVEL)
    assert unpooled["d"] == pytest.approx(1.934, abs=1e-3)
    assert unpooled["ci_low"] == pytest.approx(1.075151, abs=1e-5)
    assert unpooled["ci_high"] == pytest.approx(2.772516, abs=1e-5)
    # direction: b - a flips the sign and the interval
    flipped = g.cohens_d(b, a, pooled_sd=False, level=R_LEVEL)
    assert flipped["d"] == pytest.approx(-unpooled["d"])
    assert flipped["ci_low"] == pytest.approx(-unpooled["ci_high"], abs=1e-8)


def test_welch_comparison_and_sentence_match_report_snapshot():
    # easystats/report tests/testthat/_snaps/windows/report.htest-t-test.md, report(t.test(mtcars$wt ~ mtcars$am)):
    #   "(mean in group 0 = 3.77, mean in group 1 = 2.41) suggests that the effect is positive, statistically
    #    significant, and large (difference = 1.36, 95% CI [0.85, 1.86], t(29.23) = 5.49, p < .001;
    #    Cohen's d = 1.93, 95% CI [1.08, 2.77])"
    a, b = _wt_by_am()
    r = g.welch_comparison(a, b, 0.05, "unpooled")
    printed = (f"(mean in group 0 = {s.num(r['mean_a'])}, mean in group 1 = {s.num(r['mean_b'])}) "
               f"{s.direction(r['estimate'])}, {s.significance(r['p'], 1 - R_LEVEL)}, {s.magnitude(r['effect_size'], [0.2, 0.5, 0.8])} "
               f"(difference = {s.num(r['estimate'])}, {s.ci(r['ci_low'], r['ci_high'], level=95)}, t({s.num(r['df'])}) = "
               f"{s.num(r['statistic'])}, {s.pval(r['p'])}; Cohen's d = {s.num(r['effect_size'])}, "
               f"{s.ci(r['es_ci_low'], r['es_ci_high'], level=95)})")
    assert printed == ("(mean in group 0 = 3.77, mean in group 1 = 2.41) positive, statistically significant, large "
                       "(difference = 1.36, 95% CI [0.85, 1.86], t(29.23) = 5.49, p < 0.001; "
                       "Cohen's d = 1.93, 95% CI [1.08, 2.77])")


def test_t_to_d_reproduces_the_thesis_effect_sizes_from_its_t_and_df():
    # Not an external implementation, but the check that t_to_d is the thesis's definition:
    # thesis 5.2 prints t(15.76) = 1.96 -> d = 0.99 [-0.07, 2.02]; t(25.24) = 1.21 -> d = 0.48
    # [-0.31, 1.27]; t(7.34) = -1.04 -> d = -0.77 [-2.24, 0.75]. t is rounded there, hence abs=0.011.
    for t, df, d, lo, hi in [(1.96, 15.76, 0.99, -0.07, 2.02), (1.21, 25.24, 0.48, -0.31, 1.27),
                             (-1.04, 7.34, -0.77, -2.24, 0.75)]:
        res = g.t_to_d(t, df, R_LEVEL)
        assert res["d"] == pytest.approx(d, abs=0.011)
        assert res["ci_low"] == pytest.approx(lo, abs=0.011)
        assert res["ci_high"] == pytest.approx(hi, abs=0.011)


def test_anova_and_tukey_match_r_on_plantgrowth():
    # R: summary(aov(weight ~ group, data = PlantGrowth)): F = 4.846 on 2 and 27 df, Pr(>F) = 0.0159
    # R: TukeyHSD(aov(weight ~ group, data = PlantGrowth)) (printed in R tutorials, e.g. STHDA "One-way ANOVA
    # test in R"):  trt1-ctrl -0.371 -1.0622161 0.3202161 0.3908711
    #               trt2-ctrl  0.494 -0.1972161 1.1852161 0.1979960
    #               trt2-trt1  0.865  0.1737839 1.5562161 0.0120064
    d = pd.DataFrame({"weight": PLANT_CTRL + PLANT_TRT1 + PLANT_TRT2,
                      "group": ["ctrl"] * 10 + ["trt1"] * 10 + ["trt2"] * 10})
    a = g.one_way_anova(d, "weight", "group", 1 - R_LEVEL)
    assert (a["df1"], a["df2"]) == (2, 27)
    assert a["statistic"] == pytest.approx(4.846, abs=5e-4)
    assert a["p"] == pytest.approx(0.0159, abs=5e-5)
    tk = g.tukey_hsd(d, "weight", "group", 1 - R_LEVEL)
    assert tk["comparison"].tolist() == ["trt1-ctrl", "trt2-ctrl", "trt2-trt1"]
    expected = [(-0.371, -1.0622161, 0.3202161, 0.3908711), (0.494, -0.1972161, 1.1852161, 0.1979960),
                (0.865, 0.1737839, 1.5562161, 0.0120064)]
    _assert_tukey_rows(tk, expected, diff_tol=1e-7, ci_tol=1e-6, p_tol=1e-6)


def test_unbalanced_anova_and_tukey_kramer_match_r_on_mtcars():
    # R: summary(aov(mpg ~ factor(cyl), data = mtcars)): F = 39.7 on 2 and 29 df, p = 4.98e-09
    # R: TukeyHSD(aov(mpg ~ factor(cyl), data = mtcars)) (group sizes 11, 7, 14):
    #   6-4  -6.920779 -10.769350 -3.0722086 0.0003424
    #   8-4 -11.563636 -14.770779 -8.3564942 0.0000000
    #   8-6  -4.642857  -8.327583 -0.9581313 0.0112287
    d = pd.DataFrame({"mpg": MTCARS_MPG, "cyl": MTCARS_CYL})
    a = g.one_way_anova(d, "mpg", "cyl", 1 - R_LEVEL)
    assert (a["df1"], a["df2"]) == (2, 29)
    assert a["statistic"] == pytest.approx(39.7, abs=0.05)
    assert a["p"] == pytest.approx(4.98e-09, abs=5e-11)
    tk = g.tukey_hsd(d, "mpg", "cyl", 1 - R_LEVEL)
    assert tk["comparison"].tolist() == ["6-4", "8-4", "8-6"]
    expected = [(-6.920779, -10.769350, -3.0722086, 0.0003424), (-11.563636, -14.770779, -8.3564942, 0.0),
                (-4.642857, -8.327583, -0.9581313, 0.0112287)]
    _assert_tukey_rows(tk, expected, diff_tol=1e-6, ci_tol=1e-5, p_tol=1e-7)


def test_eta_squared_matches_effectsize_f_to_eta2():
    # easystats/effectsize tests/testthat/test-convert_statistic.R, test "eta2":
    #   F_to_eta2(4, 3, 123): 0.089, CI_low 0.014 (tolerance 0.02 there), CI_high 1
    res = g.f_to_eta2(4, 3, 123, R_LEVEL)
    assert res["eta2"] == pytest.approx(0.089, abs=5e-4)
    assert res["ci_low"] == pytest.approx(0.014, abs=0.002)
    assert res["ci_high"] == 1.0


def test_pearson_and_shapiro_match_r_on_mtcars():
    # R: cor.test(mtcars$wt, mtcars$mpg): t = -9.559, df = 30, p-value = 1.294e-10,
    #    95 % CI -0.9338264 -0.7440872, cor -0.8676594
    r = pearson(MTCARS_WT, MTCARS_MPG, 1 - R_LEVEL)
    assert r["estimate"] == pytest.approx(-0.8676594, abs=1e-7)
    assert r["df"] == 30
    assert r["p"] == pytest.approx(1.294e-10, abs=5e-14)
    assert r["ci_low"] == pytest.approx(-0.9338264, abs=1e-7)
    assert r["ci_high"] == pytest.approx(-0.7440872, abs=1e-7)
    # R: shapiro.test(mtcars$mpg): W = 0.94756, p-value = 0.1229; shapiro.test(mtcars$wt): W = 0.94326, p = 0.09265
    assert shapiro_wilk(MTCARS_MPG)["statistic"] == pytest.approx(0.94756, abs=5e-6)
    assert shapiro_wilk(MTCARS_MPG)["p"] == pytest.approx(0.1229, abs=5e-5)
    assert shapiro_wilk(MTCARS_WT)["statistic"] == pytest.approx(0.94326, abs=5e-6)
    assert shapiro_wilk(MTCARS_WT)["p"] == pytest.approx(0.09265, abs=5e-6)


def test_tukey_keeps_one_member_groups_like_r():
    # A one-member group adds no residual df but has a mean: R's TukeyHSD compares it with the pooled MSE.
    # Cross-check against the closed form (Tukey-Kramer with scipy's studentized range).
    from scipy import stats
    d = pd.DataFrame({"y": PLANT_CTRL + PLANT_TRT1 + [7.0], "g": ["a"] * 10 + ["b"] * 10 + ["c"]})
    tk = g.tukey_hsd(d, "y", "g", 1 - R_LEVEL)
    mse = (np.var(PLANT_CTRL, ddof=1) * 9 + np.var(PLANT_TRT1, ddof=1) * 9) / 18
    row = tk[tk["comparison"] == "c-a"].iloc[0]
    se = np.sqrt(mse / 2 * (1 / 10 + 1 / 1))
    q = abs(row["diff"]) / se
    assert row["p_adj"] == pytest.approx(stats.studentized_range.sf(q, 3, 18), abs=1e-4)
    assert row["n_a"] == 1


def test_magnitude_words_and_bad_thresholds():
    assert [s.magnitude(d, [0.2, 0.5, 0.8]) for d in (0.1, -0.48, 0.77, -0.99)] == ["very small", "small",
                                                                                     "medium", "large"]
    with pytest.raises(ValueError):
        s.magnitude(0.3, [0.5, 0.2, 0.8])
