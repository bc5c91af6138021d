"""Sensitivity speed-ups: contour fits shared across the cells of a job (exact), and the optional
warm start of the sphere_area and nodes cells (sensitivity.warm_start)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from conftest import sensitivity_case

import rtsa.verification.sensitivity as sens
from rtsa.geometry.fitting import magnification_values
from rtsa.verification.sensitivity import run_analysis, settings_for, shared_cell_fits, warm_settings


@pytest.fixture(scope="module")
def case():
    return sensitivity_case()


def _cells(frame):
    return frame.drop(columns="seconds").reset_index(drop=True)


def test_fits_shared_across_cells_leave_the_rotation_cells_unchanged(case):
    inputs, base, default, _ = case
    vals = [6, 3, 4]  # 3 views (0, 120, 240 deg) are views of the 6-view grid
    plain = run_analysis(inputs, "rotation", vals, base, default_result=default, label="A", cache=False)
    with shared_cell_fits() as shared:
        cached = run_analysis(inputs, "rotation", vals, base, default_result=default, label="A", cache=True)
    pd.testing.assert_frame_equal(_cells(cached), _cells(plain))
    assert shared["hits"] > 0  # the 3-view cell reused fits of the 6-view cell
    assert list(cached.n_views) == [6, 3, 4]


def test_shared_cell_fits_off_is_no_cache():
    with shared_cell_fits(False) as shared:
        assert shared is None


def test_warm_settings_restrict_the_magnification_scan_to_grid_values_near_the_default(case):
    _, base, default, _ = case
    grid = magnification_values(*base.magnification_range_pct, base.magnification_step_pct)
    m0 = default["preop_fit"]["magnification_pct"]
    j = int(np.argmin(np.abs(grid - m0)))
    w = warm_settings(base, default, 1)
    lo, hi = w.magnification_range_pct
    assert lo == grid[max(0, j - 1)] and hi == grid[min(len(grid) - 1, j + 1)]
    warm_grid = magnification_values(lo, hi, w.magnification_step_pct)
    assert len(warm_grid) < len(grid) and np.min(np.abs(warm_grid - m0)) < 1e-9
    assert warm_settings(base, default, 0).magnification_range_pct == (grid[j], grid[j])
    # nothing else changes; a fixed magnification, or no warm start, is left alone
    assert {k for k in vars(base) if getattr(base, k) != getattr(w, k)} <= {"magnification_range_pct"}
    fixed = settings_for("magnification", 90, base)
    assert warm_settings(fixed, default, 1) is fixed
    assert warm_settings(base, default, None) is base


def test_the_warm_start_switch_applies_to_sphere_area_and_nodes_only(case, monkeypatch):
    inputs, base, default, _ = case
    seen = []
    original = sens.run_cell

    def spy(inp, s):
        seen.append(tuple(s.magnification_range_pct))
        return original(inp, s)

    monkeypatch.setattr(sens, "run_cell", spy)
    run_analysis(inputs, "sphere_area", [20, 30], base, default_result=default, label="A", cache=True,
                 warm_start_steps=1)
    assert len(seen) == 2 and all(r == warm_settings(base, default, 1).magnification_range_pct for r in seen)
    assert all(r != tuple(base.magnification_range_pct) for r in seen)
    seen.clear()
    run_analysis(inputs, "sphere_area", [20, 30], base, default_result=default, label="A", cache=True)
    assert seen == [tuple(base.magnification_range_pct)] * 2  # off: the configured scan
    seen.clear()
    run_analysis(inputs, "ratio", [96, 104], base, default_result=default, label="A", cache=True, warm_start_steps=1)
    assert seen == [tuple(base.magnification_range_pct)] * 2  # ratio keeps the full scan (shared with the default)


def test_the_warm_path_gives_the_exact_path_s_cells_on_a_small_case(case):
    inputs, base, default, _ = case
    band = float(base.head_band_mm)
    vals = [band - 5.0, band, band + 5.0]
    exact = run_analysis(inputs, "sphere_area", vals, base, default_result=default, label="A", cache=True)
    warm = run_analysis(inputs, "sphere_area", vals, base, default_result=default, label="A", cache=True,
                        warm_start_steps=2)
    assert list(warm.reused) == [False, True, False]  # the default cell is still the default fit
    assert list(warm.converged) == list(exact.converged)
    # the printed digits (Tab. 6: d_T to two decimals) are the same
    assert [f"{v:.2f}" for v in warm.change_total_mm] == [f"{v:.2f}" for v in exact.change_total_mm]
    np.testing.assert_allclose(warm.magnification_preop_pct, exact.magnification_preop_pct, atol=1e-9)
