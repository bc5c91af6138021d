"""The patients stage's tables on synthetic loads: the anatomical reference, the safe-zone side,
the grid interpolated at a shoulder's prolongation, the summary and its sentence."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from conftest import as_table, round_trip
from rtsa.errors import InputDataError
from rtsa.patients import (exact_vs_grid, loads_table, patient_parameters, patient_state, shortcut_sentence,
                           summary_table, targets)
from rtsa.surgery import targets as SURG

PROL, LAT = [0.0, 10.0, 20.0], [-10.0, 0.0, 10.0]


def _load(axial, lateral):
    return 100.0 + 4.0 * axial + 1.5 * lateral + 0.1 * axial * lateral  # bilinear: interpolated exactly


def _grid():
    rows = [{"state": f"grid_p{p:g}_l{lt:g}", "kind": "grid", "prolongation_axial_mm": p,
             "prolongation_lateral_mm": lt, "cor_medial_mm": 20.0, "cor_inferior_mm": 6.0, "motion": "abduction",
             "trial": "abd01", "mode": "active", "angle_deg": 60.0, "x": 60.0, "R_N": _load(p, lt), "converged": True}
            for p in PROL for lt in LAT]
    rows.append({"state": "grid_reference", "kind": "grid_reference", "prolongation_axial_mm": 0.0,
                 "prolongation_lateral_mm": 0.0, "cor_medial_mm": 0.0, "cor_inferior_mm": 0.0,
                 "motion": "abduction", "trial": "abd01", "mode": "active", "angle_deg": 60.0, "x": 60.0,
                 "R_N": 150.0, "converged": True, "reserve_flag": True})
    return as_table(SURG.GRID_LOAD, pd.DataFrame(rows))


def _shoulder(sid, axial, lateral, r_n, medial=20.0):
    frame = pd.DataFrame([{"shoulder_id": sid, "state": f"patient_{sid}", "kind": "patient",
                           "prolongation_axial_mm": axial, "prolongation_lateral_mm": lateral,
                           "cor_medial_mm": medial, "cor_inferior_mm": 6.0, "motion": "abduction", "trial": "abd01",
                           "mode": "active", "angle_deg": 60.0, "x": 60.0, "R_N": r_n, "converged": True}])
    return as_table(targets.SHOULDER_LOAD, frame)


def _cohort(ids):
    return pd.DataFrame({"shoulder_id": ids, "patient_id": [f"P{i}" for i in ids]})


def test_loads_keep_the_cohort_and_put_each_shoulder_on_its_side(tmp_path):
    shoulders = [_shoulder("A", 5.0, 5.0, _load(5.0, 5.0)), _shoulder("B", 15.0, 0.0, 190.0),
                 _shoulder("X", 5.0, 0.0, 120.0)]  # X is not in the cohort (excluded)
    loads = loads_table(shoulders, _grid(), _cohort(["A", "B"]), body_mass_kg=50.0)
    loads = round_trip(targets.LOADS, loads, tmp_path)
    assert list(loads["shoulder_id"]) == ["A", "B"] and list(loads["patient_id"]) == ["PA", "PB"]
    assert np.allclose(loads["anatomical_R_N"], 150.0) and loads["anatomical_reserve_flag"].all()
    assert list(loads["inside"]) == [_load(5.0, 5.0) <= 150.0, False]
    assert np.isclose(loads["ratio"].iat[1], 190.0 / 150.0)
    assert np.isclose(loads["R_pct_bw"].iat[1], 100 * 190.0 / (50.0 * 9.80665))
    assert (loads["interval"] == "not built").all()


def test_the_grid_is_interpolated_at_the_shoulder_and_blank_outside_it(tmp_path):
    shoulders = [_shoulder("A", 5.0, 5.0, _load(5.0, 5.0)), _shoulder("B", 15.0, 5.0, 140.0, medial=5.0),
                 _shoulder("C", 25.0, 0.0, 300.0)]
    loads = loads_table(shoulders, _grid(), _cohort(["A", "B", "C"]), body_mass_kg=50.0)
    comp = round_trip(targets.EXACT_VS_GRID, exact_vs_grid(loads, _grid()), tmp_path).set_index("shoulder_id")
    assert np.isclose(comp.loc["A", "grid_R_N"], _load(5.0, 5.0)) and np.isclose(comp.loc["A", "difference_N"], 0)
    g = _load(15.0, 5.0)  # 175: the grid says outside, the exact load (140) inside
    assert np.isclose(comp.loc["B", "grid_R_N"], g)
    assert np.isclose(comp.loc["B", "difference_pct"], 100 * (g - 140.0) / 150.0)
    assert np.isclose(comp.loc["B", "cor_medial_offset_mm"], -15.0)
    assert comp.loc["B", "exact_inside"] and not comp.loc["B", "grid_inside"] and not comp.loc["B", "same_side"]
    assert not comp.loc["C", "in_grid"] and np.isnan(comp.loc["C", "grid_R_N"])  # prolongation beyond the grid
    summary = round_trip(targets.SUMMARY, summary_table(loads, comp.reset_index()), tmp_path)
    row = summary.iloc[0]
    assert (row["n_shoulders"], row["n_outside"], row["n_in_grid"], row["n_side_disagree"]) == (3, 1, 2, 1)
    text = shortcut_sentence(summary)
    assert f"{row['median_abs_difference_pct']:.1f} %" in text and "1 of 2 shoulder-postures" in text


def test_a_shoulder_without_a_reference_posture_is_an_error():
    grid = _grid()
    grid = grid[grid["kind"] == "grid"]
    with pytest.raises(InputDataError, match="anatomical reference"):
        loads_table([_shoulder("A", 5.0, 5.0, 100.0)], grid, _cohort(["A"]), body_mass_kg=50.0)


def test_patient_parameters_and_state():
    res = {"converged": True, "results": {"cor_medial_mm": 18.0, "cor_inferior_mm": -2.0,
                                          "prolongation_axial_mm": 12.0, "prolongation_lateral_mm": 4.0}}
    p = patient_parameters(res)
    row = patient_state("G07", p, ["A", "B"])
    assert row["state"] == "patient_G07" and row["removed_muscles"] == "A,B"
    assert [e["type"] for e in row["edits"]] == ["remove_muscles", "shift_cor", "displace_humerus"]
    assert row["edits"][1]["inferior_mm"] == -2.0 and row["edits"][2]["axial_mm"] == 12.0
    assert patient_parameters({"converged": False, "results": {}}) is None
    with pytest.raises(InputDataError, match="prolongation_lateral_mm"):
        patient_parameters({"converged": True, "results": {k: 1.0 for k in list(p)[:3]}})


def test_the_load_interval_spans_the_corners_of_the_geometry_box(tmp_path):
    from rtsa.patients import corner_interval, corners, geometry_box

    row = pd.Series({"shoulder_id": "A", "cor_medial_mm_lo": 18.0, "cor_medial_mm_hi": 22.0,
                     "cor_inferior_mm_lo": 4.0, "cor_inferior_mm_hi": 8.0, "prolongation_axial_mm_lo": 9.0,
                     "prolongation_axial_mm_hi": 13.0, "prolongation_lateral_mm_lo": -1.0,
                     "prolongation_lateral_mm_hi": 1.0})
    box = geometry_box(row)
    assert len(corners(box)) == 16 and {c["cor_medial_mm"] for c in corners(box)} == {18.0, 22.0}
    seen = []

    def solve(p):  # a load falling with medialisation, rising with prolongation
        seen.append(p)
        return pd.DataFrame([{"motion": "abduction", "angle_deg": 60.0, "mode": "active",
                              "R_N": 300.0 - 5.0 * p["cor_medial_mm"] + 3.0 * p["prolongation_axial_mm"]}])

    exact = solve({"cor_medial_mm": 20.0, "prolongation_axial_mm": 11.0})
    iv = round_trip(targets.SHOULDER_INTERVAL, corner_interval("A", exact, box, solve), tmp_path)
    assert len(seen) == 17 and iv["corners"].iat[0] == 16
    assert np.isclose(iv["R_lo_N"].iat[0], 300 - 5 * 22 + 3 * 9) and np.isclose(iv["R_hi_N"].iat[0], 300 - 5 * 18 + 3 * 13)
    loads = loads_table([_shoulder("A", 11.0, 0.0, float(exact["R_N"].iat[0]))], _grid(), _cohort(["A"]), 50.0,
                        intervals=iv)
    assert loads["R_lo_N"].iat[0] <= loads["R_N"].iat[0] <= loads["R_hi_N"].iat[0]
    assert loads["interval"].iat[0] == "corners of the geometry interval"
    with pytest.raises(InputDataError, match="no interval of cor_inferior_mm"):
        geometry_box(row.drop("cor_inferior_mm_lo"))


def test_the_posture_must_be_one_the_safe_zone_solves(repo_config):
    assert targets.config_problems(repo_config) == []
    repo_config["patients"]["posture"]["angle_deg"] = 45.0
    repo_config["patients"]["posture"]["motion"] = "shrug"
    problems = targets.config_problems(repo_config)
    assert any("angle_deg: 45.0" in p for p in problems) and any("motion: shrug" in p for p in problems)
