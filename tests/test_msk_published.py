"""The published-findings table: every row computed from results files, none tuned."""

from __future__ import annotations

import numpy as np
import pandas as pd

from conftest import as_table
from rtsa.msk import published as pu
from rtsa.msk import targets

TRIALS = {"abd01": "abduction", "abd02": "abduction", "flx01": "flexion", "shrug01": "shrug"}
FIG = {"abduction": "abd01", "flexion": "flx01", "shrug": "shrug01"}
PUB = {"approx_rel": 0.25, "negligible_pct": 10.0, "trials_spread_rel": 0.25}
SCALE = {"haeufle": 3.0, "thelen": 1.0, "mclean": 2.0, "geyer": 2.5}
BASE = {"abduction": 800.0, "flexion": 1600.0, "shrug": 200.0}


def _load(path, model, trial, scale=1.0, mode="active"):
    e = np.arange(10.0, 151.0, 1.0)
    R = BASE[TRIALS[trial]] * SCALE[model] * scale * np.sin(np.radians(e)) ** 2 + 1.0
    t = pd.DataFrame({"state": "anatomical", "model": model, "mode": mode, "trial": trial, "x": e,
                      "arm_elevation_deg": e, "R_N": R, "a:DeltoideusScapula_M": 0.3, "a:TeresMinor": 0.1})
    return str(targets.LOAD.write(as_table(targets.LOAD, t), path))  # a load table (its contract)


def _msk_paths(tmp_path, thelen_abd01_scale=1.0):
    paths = []
    for m in SCALE:
        for tr in TRIALS:
            s = thelen_abd01_scale if (m, tr) == ("thelen", "abd01") else 1.0
            paths.append(_load(tmp_path / f"{m}_{tr}.tsv", m, tr, s))
    return paths


def _rows(paths):
    return pu.msk_rows(paths, figure_trial=FIG, trials=TRIALS, reference_model="thelen", body_mass_kg=52.0,
                       published=PUB, tolerance=2.0).set_index("finding")


def test_msk_rows_read_their_numbers_from_the_load_tables(tmp_path):
    rows = _rows(_msk_paths(tmp_path))
    assert set(rows.columns) >= {"published", "regenerated", "agrees", "files", "columns"}
    r = rows.loc["Thelen 2003: about 800 N at 90 deg of abduction"]
    # at 90 deg sin^2 = 1: 800 + 1 N, 801 / (52 * 9.80665) = 157 % BW
    assert r["regenerated"] == "801 N (157 % BW)" and r["agrees"] == "yes"
    assert "thelen_abd01.tsv" in r["files"] and "thelen_abd02.tsv" in r["files"]
    assert rows.loc["Highest load with Haeufle 2014, lowest with Thelen 2003, in all motions", "agrees"] == "yes"
    assert rows.loc["Forward flexion reaches up to about 1600 N (Thelen 2003)", "agrees"] == "yes"
    assert "Bergmann et al. 2011" in rows.loc["Forward flexion reaches up to about 1600 N (Thelen 2003)", "thesis_reason"]
    assert rows.loc["Shrugging: only around 200 N", "agrees"] == "yes"
    assert rows.loc["The three trials of each motion agree (kinematics has no significant influence)", "agrees"] == "yes"
    assert rows.loc["The middle deltoid is the most active muscle in abduction, flexion and shrugging", "agrees"] == "yes"


def test_a_changed_results_file_changes_the_row_and_says_why(tmp_path):
    rows = _rows(_msk_paths(tmp_path, thelen_abd01_scale=0.4))
    r = rows.loc["Thelen 2003: about 800 N at 90 deg of abduction"]
    # mean of abd01 (0.4 * 800 + 1) and abd02 (801)
    assert r["regenerated"] == "561 N (110 % BW)" and r["agrees"] == "no"
    assert r["note"] == "The regenerated load at 90 deg of abduction is 561 N, 70 % of the published 800 N."
    assert rows.loc["The three trials of each motion agree (kinematics has no significant influence)", "agrees"] == "no"


def _paths_with(tmp_path, scale=None, extra=None):
    """Load tables of every model and trial, the models' scales ``scale`` and ``extra`` columns."""
    paths = []
    for m in SCALE:
        for tr in TRIALS:
            e = np.arange(10.0, 151.0, 1.0)
            R = BASE[TRIALS[tr]] * (scale or SCALE)[m] * np.sin(np.radians(e)) ** 2 + 1.0
            t = pd.DataFrame({"state": "anatomical", "model": m, "mode": "active", "trial": tr, "x": e,
                              "arm_elevation_deg": e, "R_N": R, **(extra or {"a:DeltoideusScapula_M": 0.3})})
            paths.append(str(targets.LOAD.write(as_table(targets.LOAD, t), tmp_path / f"{m}_{tr}.tsv")))
    return paths


ORDER = "Highest load with Haeufle 2014, lowest with Thelen 2003, in all motions"
DELTOID = "The middle deltoid is the most active muscle in abduction, flexion and shrugging"


def test_a_near_tie_is_a_tie_and_a_clear_reversal_is_no(tmp_path):
    pub = {**PUB, "tie_rel": 0.05}
    near = pu.msk_rows(_paths_with(tmp_path, {**SCALE, "geyer": 3.1}), figure_trial=FIG, trials=TRIALS,
                       reference_model="thelen", body_mass_kg=52.0, published=pub, tolerance=2.0).set_index("finding")
    assert near.loc[ORDER, "agrees"] == "tie"  # Haeufle 3 % below Geyer
    assert "5 %" in near.loc[ORDER, "rule"]
    far = pu.msk_rows(_paths_with(tmp_path, {**SCALE, "geyer": 3.5}), figure_trial=FIG, trials=TRIALS,
                      reference_model="thelen", body_mass_kg=52.0, published=pub, tolerance=2.0).set_index("finding")
    assert far.loc[ORDER, "agrees"] == "no"  # 14 % below


def test_the_deltoid_row_compares_force_among_the_glenohumeral_muscles(tmp_path):
    # the serratus (scapulothoracic) is the most active and the strongest of all; among the muscles
    # crossing the glenohumeral joint the middle deltoid carries the most force
    cols = {"a:SerratusAnterior_M": 0.5, "a:DeltoideusScapula_M": 0.3, "a:Infraspinatus_S": 0.2,
            "F:SerratusAnterior_M": 300.0, "F:DeltoideusScapula_M": 180.0, "F:Infraspinatus_S": 90.0}
    rows = _rows(_paths_with(tmp_path, extra=cols))
    r = rows.loc[DELTOID]
    assert r["agrees"] == "yes" and "mean F = 180 N" in r["regenerated"] and "SerratusAnterior_M 0.50" in r["regenerated"]
    assert "glenohumeral" in r["basis"]
    rows = _rows(_paths_with(tmp_path, extra={**cols, "F:Infraspinatus_S": 200.0}))
    assert rows.loc[DELTOID, "agrees"] == "no"


def test_every_row_names_its_basis_and_rule(tmp_path):
    rows = _rows(_msk_paths(tmp_path))
    assert (rows["basis"].str.len() > 0).all() and (rows["rule"].str.len() > 0).all()
    r = rows.loc["Thelen 2003: about 800 N at 90 deg of abduction"]
    assert "mean over abd01, abd02 (Thelen, active)" in r["basis"] and "25 %" in r["rule"]


def test_reserve_dominated_frames_are_left_out_of_the_peaks(tmp_path):
    # Haeufle's last ten abduction frames (its highest loads) are carried by the reserves
    paths = []
    for m in SCALE:
        for tr in TRIALS:
            e = np.arange(10.0, 151.0, 1.0)
            R = BASE[TRIALS[tr]] * SCALE[m] * np.sin(np.radians(e)) ** 2 + 1.0 + (e if m == "haeufle" else 0)
            frac = np.where((m == "haeufle") & (e > 140), 3.0, 0.01)
            t = pd.DataFrame({"state": "anatomical", "model": m, "mode": "active", "trial": tr, "x": e,
                              "arm_elevation_deg": e, "R_N": R, "reserve_fraction": frac, "a:DeltoideusScapula_M": 0.3})
            paths.append(str(targets.LOAD.write(as_table(targets.LOAD, t), tmp_path / f"{m}_{tr}.tsv")))
    name = "Haeufle 2014: values up to 6000 N in abduction"
    kept = pu.msk_rows(paths, figure_trial=FIG, trials=TRIALS, reference_model="thelen", body_mass_kg=52.0,
                       published=PUB, tolerance=2.0).set_index("finding").loc[name]
    ruled = pu.msk_rows(paths, figure_trial=FIG, trials=TRIALS, reference_model="thelen", body_mass_kg=52.0,
                        published={**PUB, "reserve_dominated_fraction": 0.5}, tolerance=2.0).set_index("finding").loc[name]
    e = np.arange(10.0, 141.0, 1.0)
    peak = (800.0 * 3.0 * np.sin(np.radians(e)) ** 2 + 1.0 + e).max()
    assert ruled["regenerated"].startswith(f"{peak:.0f} N") and "(10 reserve-dominated frames left out)" in ruled["regenerated"]
    assert kept["regenerated"] != ruled["regenerated"] and "left out" not in kept["regenerated"]
    assert "50 % of the gravity torque" in ruled["basis"]
