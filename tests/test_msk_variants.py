"""The three largest disagreements under variants of the settings (rtsa.msk.variants), on real
geometry of the OpenSim data: a few frames of one abduction and one flexion trial."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from conftest import MSK_MODEL as MODEL, ROOT, load_config, msk_trial, round_trip
from rtsa.msk import targets
from rtsa.msk.variants import check_settings, solve_variants

CFG = load_config()["msk"]
ANGLES = {"abd01": [60.0, 89.0, 90.0, 91.0], "flx01": [60.0, 90.0]}   # arm elevation of the exported frames [deg]


@pytest.fixture(scope="module")
def inputs():
    from rtsa.msk.paths import export_trial
    from rtsa.msk.stage import muscle_parameters, segment_parameters

    geos = {("anatomical", t): export_trial(MODEL, msk_trial(t), x_axis="arm_elevation", step=1.0, at=at,
                                             arm_bodies=CFG["arm_bodies"]) for t, at in ANGLES.items()}
    geos[("rtsa", "flx01")] = geos[("anatomical", "flx01")]   # a "state" identical to the anatomical one
    tab9 = {s: muscle_parameters(MODEL, ROOT / "config" / "muscles.tsv", s) for s in ("table", "table_scaled")}
    tab10 = segment_parameters(MODEL, ROOT / "config" / "segments.tsv", "table")
    return geos, tab9, tab10


def _msk():
    m = copy.deepcopy(CFG)
    m["trials"] = {"abd01": "abduction", "flx01": "flexion"}
    return m


SETTINGS = {"table_scaled": {"key": "muscle_parameters", "value": "table_scaled"},
            "floor": {"key": "solver.activation_min", "value": 0.01},
            "gh": {"key": "x_axis", "value": "shoulder_elv"}}


def _solve(geo, tab9, tab10, **solver):
    from rtsa.msk.stage import solve_load

    return solve_load(geo, tab9, tab10, "thelen", CFG["muscle_models"], {**CFG["solver"], **solver},
                      CFG["equilibrium_coordinates"], CFG["arm_bodies"], modes=("active",))["active"].table


def test_each_variant_is_the_solver_under_its_one_setting(inputs, tmp_path):
    geos, tab9, tab10 = inputs
    out = solve_variants(geos, tab9, tab10, msk=_msk(), settings=SETTINGS, pair=("rtsa", "flx01"))
    round_trip(targets.VARIANTS, out, tmp_path)                      # the table is its contract's
    assert out["variant"].tolist() == ["thesis", "default", "table_scaled", "floor", "gh"]
    row = out.set_index("variant")
    abd, flx = geos[("anatomical", "abd01")], geos[("anatomical", "flx01")]
    # the run's settings: R at the frame at 90 deg of arm elevation, the peaks' ratio
    t, f = _solve(abd, tab9["table"], tab10), _solve(flx, tab9["table"], tab10)
    at90 = float(t.loc[(t["arm_elevation_deg"] - 90.0).abs().idxmin(), "R_N"])
    assert row.loc["default", "abduction_90_N"] == pytest.approx(at90, rel=1e-9)
    assert row.loc["default", "flexion_over_abduction"] == pytest.approx(f["R_N"].max() / t["R_N"].max(), rel=1e-9)
    assert row.loc["default", "frames"] == len(ANGLES["abd01"]) + 2 * len(ANGLES["flx01"])
    assert row.loc["default", "not_converged"] == 0
    # the same geometry as "after": no change, whatever the setting
    assert np.allclose(out.loc[out["variant"] != "thesis", "rtsa_flexion_change_pct"].astype(float), 0.0, atol=1e-9)
    # one setting changed: the solver under exactly that setting
    scaled = _solve(abd, tab9["table_scaled"], tab10)
    assert row.loc["table_scaled", "abduction_90_N"] == pytest.approx(
        float(scaled.loc[(scaled["arm_elevation_deg"] - 90.0).abs().idxmin(), "R_N"]), rel=1e-9)
    floor = _solve(abd, tab9["table"], tab10, activation_min=0.01)
    assert row.loc["floor", "abduction_peak_N"] == pytest.approx(floor["R_N"].max(), rel=1e-9)
    assert row.loc["floor", "abduction_peak_N"] > row.loc["default", "abduction_peak_N"]   # a floor adds force
    # the elevation definition: these frames reach no 90 deg of the GH coordinate, so no value
    assert (t["shoulder_elv_deg"] < 88.0).all()
    assert row.loc["gh", "abduction_90_trials"] == 0 and np.isnan(row.loc["gh", "abduction_90_N"])
    assert row.loc["gh", "abduction_peak_N"] == row.loc["default", "abduction_peak_N"]     # same frames
    assert row.loc["gh", "cpu_s"] == 0.0                                                  # reuses the run's solves
    # the sentences carry the rows' numbers
    assert f"{row.loc['default', 'abduction_90_N']:.0f} N at 90 deg" in row.loc["default", "sentence"]
    assert "msk.muscle_parameters = table_scaled" in row.loc["default", "sentence"]          # names the closest
    assert "NA at 90 deg of abduction" in row.loc["gh", "sentence"]
    assert row.loc["thesis", "abduction_90_N"] == 800.0 and row.loc["thesis", "flexion_over_abduction"] == 2.0


def test_a_variant_of_an_unknown_setting_is_refused():
    with pytest.raises(ValueError, match="variant bad: 'solver.tendon' is not a setting"):
        check_settings({"bad": {"key": "solver.tendon", "value": "rigid"}})
    with pytest.raises(ValueError, match="muscle_parameters 'fitted'"):
        check_settings({"bad": {"key": "muscle_parameters", "value": "fitted"}})
    check_settings(CFG["variants"])                                  # the defaults are valid
