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
