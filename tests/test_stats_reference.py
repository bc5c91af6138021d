"""Statistics helpers against values published by other implementations."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from rtsa.stats.agreement import icc21
from rtsa.stats.inference import pearson, shapiro_wilk, welch_ttest

# Shrout & Fleiss (1979), Table 2: 6 targets rated by 4 judges; ICC(2,1) = 0.29 in the paper.
# The 95 % CI 0.019-0.761 is the one R's psych::ICC and pingouin's documentation print.
SHROUT_FLEISS = np.array([[9, 2, 5, 8], [6, 1, 3, 2], [8, 4, 6, 8], [7, 1, 2, 6], [10, 5, 6, 9], [6, 2, 4, 7]])

# R's `sleep` data set (Cushny & Peebles): extra sleep [h] with two drugs.
SLEEP_1 = [0.7, -1.6, -0.2, -1.2, -0.1, 3.4, 3.7, 0.8, 0.0, 2.0]
SLEEP_2 = [1.9, 0.8, 1.1, 0.1, -0.1, 4.4, 5.5, 1.6, 4.6, 3.4]


def test_icc21_matches_shrout_fleiss_table2():
    long = pd.DataFrame(
        [(t, j, SHROUT_FLEISS[t, j]) for t in range(6) for j in range(4)], columns=["target", "judge", "rating"]
    )
    res = icc21(long, "target", "judge", "rating")
    assert res["icc"] == pytest.approx(0.2898, abs=5e-4)
    assert res["ci_low"] == pytest.approx(0.019, abs=1e-3)
    assert res["ci_high"] == pytest.approx(0.761, abs=1e-3)
    assert (res["n_targets"], res["n_raters"]) == (6, 4)


def test_icc21_uses_only_targets_read_by_every_rater():
    long = pd.DataFrame(
        [(t, j, SHROUT_FLEISS[t, j]) for t in range(6) for j in range(4)] + [(99, 0, 1.0)],
        columns=["target", "judge", "rating"],
    )
    assert icc21(long, "target", "judge", "rating")["n_targets"] == 6


def test_welch_t_test_matches_r_t_test_on_sleep():
    # R: t.test(extra ~ group, data = sleep)
    #   t = -1.8608, df = 17.776, p-value = 0.07939, 95 % CI -3.3654832 0.2054832
    res = welch_ttest(SLEEP_1, SLEEP_2, 0.05)
    assert res["statistic"] == pytest.approx(-1.8608, abs=1e-4)
    assert res["df"] == pytest.approx(17.776, abs=1e-3)
    assert res["p"] == pytest.approx(0.07939, abs=1e-5)
    assert res["ci_low"] == pytest.approx(-3.3654832, abs=1e-6)
    assert res["ci_high"] == pytest.approx(0.2054832, abs=1e-6)
    assert res["estimate"] == pytest.approx(-1.58)


def test_pearson_matches_r_cor_test_documentation_example():
    # R: example(cor.test), data of Hollander & Wolfe (1973), p. 187:
    #   cor.test(x, y)  ->  t = 1.8411, df = 7, p-value = 0.1082,
    #   95 % CI -0.1497426 0.8955795, cor 0.5711816
    x = [44.4, 45.9, 41.9, 53.3, 44.7, 44.1, 50.7, 45.2, 60.1]
    y = [2.6, 3.1, 2.5, 5.0, 3.6, 4.0, 5.2, 2.8, 3.8]
    res = pearson(x, y, 0.05)
    assert res["estimate"] == pytest.approx(0.5711816, abs=1e-6)
    assert res["df"] == 7
    assert res["p"] == pytest.approx(0.1082, abs=1e-4)
    assert res["ci_low"] == pytest.approx(-0.1497426, abs=1e-6)
    assert res["ci_high"] == pytest.approx(0.8955795, abs=1e-6)


def test_shapiro_wilk_matches_r_on_sleep():
    # R: shapiro.test(sleep$extra)  ->  W = 0.94607, p-value = 0.3114
    res = shapiro_wilk(SLEEP_1 + SLEEP_2)
    assert res["statistic"] == pytest.approx(0.94607, abs=1e-5)
    assert res["p"] == pytest.approx(0.3114, abs=1e-4)
