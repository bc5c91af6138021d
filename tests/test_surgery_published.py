"""The published-findings table of the virtual-RTSA chapter: every row computed from the stage's
results files, none tuned (the rows share their helpers with the joint-load chapter's)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from conftest import as_table
from rtsa.surgery import targets
from rtsa.surgery.published import surgery_rows


def _write(table, frame, path):
    """A test's few columns written as a table of the stage (the other columns blank)."""
    table.write(as_table(table, frame), path)

FIG = {"abduction": "abd01", "flexion": "flx01", "shrug": "shrug01"}
PUB = {"approx_rel": 0.25, "negligible_pct": 10.0, "trials_spread_rel": 0.25, "angle_tolerance_deg": 2.0}
BASE = {"abduction": 800.0, "flexion": 1600.0, "shrug": 200.0}


def test_surgery_rows_read_the_summary_safe_zone_grid_and_load_tables(tmp_path):
    summ = []
    for state, changes in (("no_rc", {"abduction": 3.0, "flexion": -2.0, "shrug": 40.0}),
                           ("rtsa", {"abduction": -8.0, "flexion": 30.0, "shrug": 150.0})):
        for motion, c in changes.items():
            before = BASE[motion]
            for at, rb in (("mean", before), ("peak", before * 1.2)):
                ra = rb * (1 + c / 100) if at == "mean" else (rb * (1 + c / 100) if motion != "shrug" else 1500.0)
                summ.append({"state": state, "motion": motion, "trial": FIG[motion], "mode": "active", "at": at,
                             "R_before_N": rb, "R_after_N": ra, "change_pct": 100 * (ra - rb) / rb})
    _write(targets.COMPARISON_SUMMARY, pd.DataFrame(summ), tmp_path / "summary.tsv")
    comp = pd.DataFrame({"motion": "flexion", "mode": "active", "x": [1.0, 2.0],
                         **{f"{k}_N_before": [10.0, 20.0] for k in ("Rx", "Ry", "Rz")},
                         **{f"{k}_N_after": [30.0, 50.0] for k in ("Rx", "Ry", "Rz")}})
    _write(targets.COMPARISON, comp, tmp_path / "comp.tsv")
    zone = []
    for motion, vals in (("abduction", [(30, 25.0, 10.0), (60, 35.0, 0.0), (90, 24.0, -5.0)]),
                         ("flexion", [(30, 30.0, 0.0), (60, 11.0, 5.0), (90, float("nan"), float("nan"))])):
        for angle, p, best in vals:
            zone.append({"motion": motion, "angle_deg": float(angle), "mode": "active",
                         "largest_prolongation_lat0_mm": p, "best_lateral_mm": best,
                         "safe_fraction": 0.0 if np.isnan(p) else 0.5,
                         "max_grid_R_N": {30: 2000.0, 60: 900.0, 90: 1000.0}[angle],
                         "anatomical_R_N": (800.0 if motion == "abduction" else 900.0 + angle)})
    _write(targets.SAFE_ZONE, pd.DataFrame(zone), tmp_path / "zone.tsv")
    grid = pd.DataFrame({"kind": ["grid", "grid_reference"], "mode": "active", "motion": "abduction",
                         "angle_deg": 30.0, "prolongation_axial_mm": [40.0, 0.0], "prolongation_lateral_mm": 0.0,
                         "R_N": [3200.0, 800.0]})
    _write(targets.GRID_LOAD, grid, tmp_path / "grid.tsv")
    for name, f in (("before", 200.0), ("after", 90.0)):
        _write(targets.LOAD, pd.DataFrame({"x": [1.0, 2.0], "F:DeltoideusScapula_M": f}), tmp_path / f"{name}.tsv")
    rows = surgery_rows(summary_path=tmp_path / "summary.tsv", comparison_rtsa_path=tmp_path / "comp.tsv",
                        safe_zone_path=tmp_path / "zone.tsv", grid_path=tmp_path / "grid.tsv",
                        before_path=tmp_path / "before.tsv", after_path=tmp_path / "after.tsv",
                        body_mass_kg=52.0, published=PUB).set_index("finding")
    assert (rows["agrees"] == "yes").all(), rows.loc[rows["agrees"] != "yes", ["regenerated", "note"]]
    assert rows.loc["Middle deltoid force about halved after RTSA (active abduction)", "regenerated"].startswith("0.45")
    assert rows.loc["Prolongation greater than 3 cm could increase the load more than three times",
                    "regenerated"].startswith("up to x4.00")
    assert "zone.tsv" in rows.loc["Safe zone at 30 deg of abduction", "files"]
    assert rows.loc["After RTSA in flexion all components of the reaction more than double", "regenerated"] == \
        "Rx x2.50, Ry x2.50, Rz x2.50"
    assert (rows["basis"].str.len() > 0).all() and (rows["rule"].str.len() > 0).all()
    assert "abd01 (abduction)" in rows.loc["After RTSA: slightly lower load in active abduction", "basis"]


def test_qualifiers_are_tested(tmp_path):
    """'slightly lower' fails on a large fall; 'unlike abduction' fails when abduction rises too."""
    from rtsa.surgery import published as sp

    S = pd.DataFrame([{"state": st, "motion": m, "trial": FIG[m], "mode": "active", "at": at, "R_before_N": 100.0,
                       "R_after_N": 100.0 * (1 + c / 100), "change_pct": c}
                      for st, ch in (("no_rc", {"abduction": 3.0, "flexion": -2.0, "shrug": 40.0}),
                                     ("rtsa", {"abduction": -30.0, "flexion": 30.0, "shrug": 150.0}))
                      for m, c in ch.items() for at in ("mean", "peak")])
    _write(targets.COMPARISON_SUMMARY, S, tmp_path / "summary.tsv")
    comp = pd.DataFrame({"motion": "flexion", "mode": "active", "x": [1.0],
                         **{f"{k}_N_before": [10.0] for k in ("Rx", "Ry", "Rz")},
                         **{f"{k}_N_after": [30.0] for k in ("Rx", "Ry", "Rz")}})
    _write(targets.COMPARISON, comp, tmp_path / "comp.tsv")
    zone = pd.DataFrame([{"motion": m, "angle_deg": float(a), "mode": "active", "largest_prolongation_lat0_mm": 20.0,
                          "best_lateral_mm": 0.0, "safe_fraction": 0.5, "max_grid_R_N": 1000.0,
                          "anatomical_R_N": 500.0 + a * (2 if m == "flexion" else 1)}
                         for m in ("abduction", "flexion") for a in (30, 60, 90)])
    _write(targets.SAFE_ZONE, zone, tmp_path / "zone.tsv")
    grid = pd.DataFrame({"kind": ["grid", "grid_reference"], "mode": "active", "motion": "abduction", "trial": "abd01",
                         "angle_deg": 30.0, "prolongation_axial_mm": [40.0, 0.0], "prolongation_lateral_mm": 0.0,
                         "R_N": [3200.0, 800.0]})
    _write(targets.GRID_LOAD, grid, tmp_path / "grid.tsv")
    for name in ("before", "after"):
        _write(targets.LOAD, pd.DataFrame({"x": [1.0], "F:DeltoideusScapula_M": 100.0}), tmp_path / f"{name}.tsv")
    rows = sp.surgery_rows(summary_path=tmp_path / "summary.tsv", comparison_rtsa_path=tmp_path / "comp.tsv",
                           safe_zone_path=tmp_path / "zone.tsv", grid_path=tmp_path / "grid.tsv",
                           before_path=tmp_path / "before.tsv", after_path=tmp_path / "after.tsv",
                           body_mass_kg=52.0, published=PUB).set_index("finding")
    assert rows.loc["After RTSA: slightly lower load in active abduction", "agrees"] == "no"  # -30 %: not slight
    r = rows.loc["Unlike abduction, the load increases with the angle of forward flexion"]
    assert r["agrees"] == "no" and r["note"] == "The abduction load increases too."
    assert "at 30 deg of abduction, prolongation 40 mm" in \
        rows.loc["Prolongation greater than 3 cm could increase the load more than three times", "regenerated"]
