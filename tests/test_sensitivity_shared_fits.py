"""Sensitivity speed-up: contour fits shared across the cells of an analysis (exact)."""

from __future__ import annotations

import pandas as pd
import pytest
from conftest import sensitivity_case

from rtsa.verification.sensitivity import run_analysis, shared_cell_fits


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
