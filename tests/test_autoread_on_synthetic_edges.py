"""The automatic reading of the implant's edges on synthetic radiographs with known edges: it finds
them to a fraction of a pixel, refuses images without a readable implant with the reason, and its
readings enter the cohort through the readings switch."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from conftest import project_config
from rtsa.demo.films import render_radiograph
from rtsa.magnification.autoread import AutoreadSettings, read_edges
from rtsa.magnification.measure import cohort_table
from rtsa.magnification.statistics import auto_agreement_table, bland_altman, icc_table

SPACING = 0.136


@pytest.fixture(scope="module")
def settings():
    return AutoreadSettings.from_config(project_config()["magnification"])


def _image(k, magnification_pct, rows=512, cols=512):
    g = np.random.default_rng(k)
    width = (1 + magnification_pct / 100) * 36.6 / SPACING
    angle = np.radians(g.uniform(-20, 20))
    centre = (cols / 2 + g.uniform(-0.05, 0.05) * cols, rows / 2 + g.uniform(-0.05, 0.05) * rows)
    return render_radiograph(np.random.default_rng([99, k]), rows, cols, width, angle, centre), width


@pytest.mark.parametrize("k, m", [(0, 6.0), (1, 11.9), (2, 18.0), (3, 14.0)])
def test_edges_of_synthetic_radiographs_are_found_within_a_fraction_of_a_pixel(settings, k, m):
    img, width = _image(k, m)
    res = read_edges(img, SPACING, settings)
    assert res.status == "read", res.reason
    assert res.confidence >= settings.min_confidence
    assert abs(res.diameter_px - width) < 1.0  # < 0.35 percentage points of M
    assert res.edge_angle_deg < 0.5 and res.stretch_mm >= settings.min_edge_length_mm
    measured_m = (res.diameter_px * SPACING / 36.6 - 1) * 100
    assert measured_m == pytest.approx(m, abs=0.3)


def test_an_image_without_an_implant_is_refused_with_the_reason(settings):
    rng = np.random.default_rng(5)
    y, x = np.mgrid[0:512, 0:512]
    img = 800 + 200 * x / 512 + rng.normal(0, 30, (512, 512))
    res = read_edges(img, SPACING, settings)
    assert res.status == "refused"
    assert "no humeral body found" in res.reason and "read it manually" in res.reason


def test_a_bright_band_of_the_wrong_width_or_too_short_is_refused(settings):
    # a straight bright band half the implant's width (e.g. only the stem in the field)
    img, _ = _image(7, 12.0)
    y, x = np.mgrid[0:512, 0:512]
    band = 900 + 2000 * (np.abs(x - 256) < 60) + np.random.default_rng(1).normal(0, 30, (512, 512))
    assert read_edges(band, SPACING, settings).status == "refused"
    # the implant's body collimated away but for a 6 mm stretch
    short = img.copy()
    short[:, :] = np.where((y < 230) | (y > 274), 3500.0, short)
    res = read_edges(short, SPACING, settings)
    assert res.status == "refused" and res.reason


def test_the_readings_switch_chooses_the_cohort_reading():
    sheet = pd.DataFrame({"image_id": ["A", "B", "C"], "patient_id": ["1", "2", "3"], "sex": ["F", "M", "F"],
                          "age": [70, 71, 72], "height_cm": [160, 175, 165], "weight_kg": [70, 90, 75]})
    per_image = pd.DataFrame({"image_id": ["A", "A", "B", "C"], "observer": ["main", "auto", "auto", "main"],
                              "diameter_mm": [41.0, 41.1, 40.0, 42.0], "magnification_pct": [12.0, 12.3, 9.3, 14.8]})
    excl = pd.DataFrame({"image_id": ["B"], "observer": ["main"], "reason": ["too few points"]})
    manual, ex_manual = cohort_table(sheet, per_image, excl, "main", readings="manual", auto_observer="auto")
    assert list(manual.image_id) == ["A", "C"] and "B" in set(ex_manual.image_id)
    auto, ex_auto = cohort_table(sheet, per_image, excl, "main", readings="auto", auto_observer="auto")
    assert list(auto.image_id) == ["A", "B"] and list(auto.observer) == ["auto", "auto"]
    assert "not annotated by 'auto'" in ex_auto[ex_auto.image_id == "C"].reason.iloc[-1]
    both, _ = cohort_table(sheet, per_image, excl, "main", readings="auto_where_missing", auto_observer="auto")
    assert dict(zip(both.image_id, both.observer)) == {"A": "main", "B": "auto", "C": "main"}
    with pytest.raises(ValueError):
        cohort_table(sheet, per_image, excl, "main", readings="auto", auto_observer=None)


def test_agreement_of_the_automatic_reading_and_the_thesis_icc_without_it():
    rng = np.random.default_rng(3)
    truth = rng.normal(12, 3, 20)
    rows = [{"image_id": f"R{i}", "observer": o, "magnification_pct": t + rng.normal(0, 0.15) + (0.1 if o == "auto" else 0)}
            for i, t in enumerate(truth) for o in ("main", "ind1", "ind2", "ind3", "auto")]
    per_image = pd.DataFrame(rows)
    table = auto_agreement_table(per_image, "main", "auto").set_index("name")
    assert table.loc["icc_auto_main", "n_raters"] == 2 and table.loc["icc_independent_auto", "n_raters"] == 4
    assert table.loc["icc_auto_main", "icc"] > 0.99
    ba = table.loc["bland_altman_auto_main"]
    assert ba["loa_low"] < ba["bias"] < ba["loa_high"] and ba["bias"] == pytest.approx(0.1, abs=0.1)
    assert bland_altman([1.0, 2.0, 3.0], [0.0, 1.0, 2.0])["bias"] == 1.0
    icc = icc_table(per_image, "main", False, not_raters=("auto",))
    assert icc.iloc[0]["raters"] == "ind1,ind2,ind3"
