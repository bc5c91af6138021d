"""Sensitivity analysis (thesis 4.2.12, Tab. 3-7): grid -> settings, cells, non-convergence as a
result, caching that leaves the tables unchanged, aggregation, printed layout and Fig. 51-55."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from conftest import cheap_settings, round_trip, sensitivity_case

from rtsa.figures.sensitivity import sensitivity_figure
from rtsa.geometry.fitting import magnification_values
from rtsa.verification.sensitivity import (
    LONG_COLUMNS,
    aggregate,
    display_table,
    marked_value,
    overrides,
    run_analysis,
    settings_for,
)


@pytest.fixture(scope="module")
def case():
    return sensitivity_case()


def test_grid_values_map_to_the_geometry_settings():
    assert overrides("rotation", 72) == {"rotation_increment_deg": 5.0}
    assert overrides("rotation", 45) == {"rotation_increment_deg": 8.0}
    # Tab. 4: the printed % is the scale image -> true size, 100 / (1 + M/100)
    m = overrides("magnification", 90)["fixed_magnification_pct"]
    assert m == pytest.approx(11.111111) and 1 / (1 + m / 100) == pytest.approx(0.90)
    assert overrides("magnification", 100) == {"fixed_magnification_pct": 0.0}
    assert overrides("ratio", 103) == {"fixed_clavicle_ratio": pytest.approx(1.03)}
    assert overrides("sphere_area", 25) == {"head_band_mm": 25.0}
    assert overrides("nodes", 8000) == {"mesh_nodes": 8000}
    s = settings_for("nodes", 8000, cheap_settings())
    assert s.mesh_nodes == 8000 and s.rotation_increment_deg == 30.0  # one setting at a time
    for bad in (("rotation", 7.5), ("nodes", 2), ("magnification", 0), ("colour", 3)):
        with pytest.raises(ValueError):
            overrides(*bad)


def test_default_marks_follow_the_thesis():
    base = cheap_settings(rotation_increment_deg=5.0, head_band_mm=25.0, mesh_nodes=10000)
    assert marked_value("rotation", [18, 36, 72, 360], base, None) == 72
    assert marked_value("sphere_area", [5, 20, 25, 30], base, None) == 25
    assert marked_value("nodes", [60000, 10000, 8000], base, None) == 10000
    assert marked_value("nodes", [60000, 8000], base, None) is None
    opt = {"preop_fit": {"magnification_pct": 12.0}, "clavicle_fit": {"mutual_magnification": 1.024}}
    assert marked_value("magnification", [85, 87, 90, 93], base, opt) == 90  # 100/1.12 = 89.3
    assert marked_value("ratio", [100, 102, 103], base, opt) == 102


def test_cells_vary_one_setting_and_reuse_the_default(case, tmp_path):
    from rtsa.verification import targets

    inputs, base, default, truth = case
    t = run_analysis(inputs, "rotation", [6, 12], base, default_result=default, label="A", cache=True)
    assert list(t.columns) == LONG_COLUMNS
    round_trip(targets.SENS_CELLS, t, tmp_path)  # the cells' contract
    assert list(t.n_views) == [6, 12]
    assert list(t.reused) == [False, True]  # 12 views is the default (30 deg)
    assert list(t.is_default) == [False, True]
    assert t.loc[1, "change_total_mm"] == default["results"]["change_total_mm"]
    assert t.converged.all()
    assert t.loc[1, "change_total_mm"] == pytest.approx(truth["change_total_mm"], abs=2.5)


def test_caching_leaves_the_ratio_table_unchanged(case):
    inputs, base, default, _ = case
    vals = [96, 100, 104]
    cached = run_analysis(inputs, "ratio", vals, base, default_result=default, label="A", cache=True)
    plain = run_analysis(inputs, "ratio", vals, base, default_result=default, label="A", cache=False)
    pd.testing.assert_frame_equal(cached.drop(columns="seconds"), plain.drop(columns="seconds"))
    assert list(cached.clavicle_ratio[:3]) == pytest.approx([0.96, 1.00, 1.04])
    assert cached.iloc[-1]["row"] == "optimised"
    assert cached.iloc[-1]["change_total_mm"] == default["results"]["change_total_mm"]
    # the ratio moves the postoperative state: d_T is not the same for every ratio
    assert np.ptp(cached.change_total_mm[:3]) > 0.5


def test_a_fit_that_does_not_converge_is_a_flagged_nan_not_a_crash(case):
    inputs, base, default, _ = case
    # contour scale 60 % (M = 67 %): far outside the contour's size, the IoU stays below the threshold
    t = run_analysis(inputs, "magnification", [60, 89], base, default_result=default, label="A", cache=True)
    bad, good = t.iloc[0], t.iloc[1]
    assert not bad.converged and np.isnan(bad.change_total_mm) and np.isfinite(bad.change_total_raw_mm)
    assert bad.flag.startswith("not converged") and "humerus" in bad.flag
    assert good.converged and np.isfinite(good.change_total_mm)
    assert good.magnification_preop_pct == pytest.approx(100 * (100 / 89 - 1))
    # a setting with which the method cannot run at all: a sphere through (almost) one node
    t = run_analysis(inputs, "sphere_area", [1e-6], base, default_result=default, label="A", cache=True)
    assert not t.converged[0] and t.flag[0].startswith("failed") and np.isnan(t.change_total_mm[0])


def _long(analysis="sphere_area"):
    rows = []
    for lab, sid in (("A", "G07"), ("B", "G02")):
        for v, d, ok in ((20, 17.0, True), (25, 17.5, True), (30, np.nan, False)):
            r = dict.fromkeys(LONG_COLUMNS, np.nan)
            r.update(analysis=analysis, label=lab, shoulder_id=sid, patient_id="P", row="grid", value=float(v),
                     setting="head_band_mm", setting_value=float(v), is_default=v == 25, converged=ok,
                     flag="" if ok else "not converged: clavicle", change_total_mm=d + (lab == "B"),
                     change_total_raw_mm=30.0 if not ok else d, reused=False, seconds=1.0)
            rows.append(r)
    return pd.DataFrame(rows, columns=LONG_COLUMNS)


def test_aggregate_orders_by_draw_and_grid_and_checks_completeness():
    long = _long()
    sel = pd.DataFrame({"label": ["A", "B"], "shoulder_id": ["G07", "G02"]})
    shuffled = [long.iloc[[5, 3, 4]], long.iloc[[2, 0, 1]]]
    out = aggregate(shuffled, sel, "sphere_area", [30, 25, 20])
    assert list(out.shoulder_id) == ["G07"] * 3 + ["G02"] * 3
    assert list(out.value[:3]) == [30, 25, 20]
    with pytest.raises(ValueError, match="G02"):
        aggregate([long.iloc[:3]], sel, "sphere_area", [20, 25, 30])
    with pytest.raises(ValueError, match="other analyses"):
        aggregate([long.assign(analysis="nodes")], sel, "sphere_area", [20, 25, 30])


def test_printed_table_shows_dash_for_non_convergence_and_marks_the_default():
    from rtsa.verification import targets

    t = display_table(_long(), "sphere_area")
    assert list(t.columns) == ["row", "value", "setting", "Patient A", "Patient B"]
    targets.SENS_TABLE.check(t)
    assert list(t["Patient A"]) == ["17.00", "17.50*", "-"]
    assert list(t["Patient B"]) == ["18.00", "18.50*", "-"]
    assert list(t.setting) == ["20 mm", "25 mm", "30 mm"]


@pytest.mark.parametrize("analysis", ["sphere_area", "rotation"])
def test_figures_draw_from_the_table_with_gaps(tmp_path, analysis):
    long = _long(analysis)
    if analysis == "rotation":
        long["value"] = long["value"].map({20.0: 18.0, 25.0: 72.0, 30.0: 360.0})
    written = sensitivity_figure(long, analysis, tmp_path / "fig", {"dpi": 50, "formats": ["png", "pdf"]})
    assert [p.suffix for p in written] == [".png", ".pdf"] and all(p.stat().st_size > 1000 for p in written)
    with pytest.raises(ValueError):
        sensitivity_figure(long.iloc[:0], analysis, tmp_path / "empty")


def test_the_magnification_grid_of_the_thesis_lies_around_the_scanned_range():
    """The scanned M range of the default fit, as contour scales, is inside Tab. 4's 80-105 %."""
    scales = 100 / (1 + magnification_values(5.74, 20.31, 0.5) / 100)
    assert 80 < scales.min() < scales.max() < 100


def test_config_sections_match_their_schemas(repo_config, root):
    import jsonschema
    import yaml

    for section in ("verification", "sensitivity"):
        schema = yaml.safe_load((root / "config" / "schema" / f"{section}.schema.yaml").read_text())
        v = jsonschema.Draft202012Validator(schema)
        v.validate(repo_config[section])
        bad = dict(repo_config[section], n_shoulderz=3)
        assert any("n_shoulderz" in e.message for e in v.iter_errors(bad))
    schema = yaml.safe_load((root / "config" / "schema" / "sensitivity.schema.yaml").read_text())
    bad = dict(repo_config["sensitivity"], grids=dict(repo_config["sensitivity"]["grids"], rotation=[0, 72]))
    assert list(jsonschema.Draft202012Validator(schema).iter_errors(bad))
    assert repo_config["sensitivity"]["grids"]["rotation"] == [18, 24, 30, 36, 45, 72, 120, 180, 360]  # Tab. 3
