"""Unit tests of rtsa.surgery that need no OpenSim: parameters, states, safe zone, comparisons."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
import yaml

from conftest import project_config, round_trip
from rtsa.cohort import targets as cohort_targets
from rtsa.errors import InputDataError
from rtsa.figures import registry as figure_registry
from rtsa.surgery import loads as sl, states as ss
from rtsa.surgery import targets as surgery_targets

TOLERANCE = project_config()["surgery"]["safe_zone"]["angle_tolerance_deg"]
FIXED = {"cor_medial_mm": 19.9, "cor_inferior_mm": 6.2, "prolongation_axial_mm": 15.2,
         "prolongation_lateral_mm": 11.8}


def _cfg(**over):
    cfg = {
        "parameters": {"source": "auto", "statistics": str(cohort_targets.STATISTICS), "fixed": dict(FIXED)},
        "removed_muscles": ["Subscapularis_S", "Supraspinatus_A", "BIC_long"],
        "cor_carry_wraps": [],
        "model": "thelen",
        "comparison_trials": {"abduction": "abd01", "flexion": "flx01", "shrug": "shrug01"},
        "safe_zone": {"trials": {"abduction": "abd01"}, "prolongation_mm": {"start": -10, "stop": 20, "step": 10},
                      "lateral_mm": {"start": -10, "stop": 10, "step": 10}, "angles_deg": [30, 60, 90]},
        "fig107": {"prolongations_mm": [0.0, "cohort"], "lateral_mm": 0.0},
    }
    cfg.update(over)
    return cfg


def _statistics(path, means):
    rows = [{"name": "descriptive", "groups": "all", "variable": k, "estimate": v, "n": 10} for k, v in means.items()]
    rows.append({"name": "shapiro_wilk", "groups": "all", "variable": "cor_medial_mm", "estimate": 99.0, "n": 10})
    pd.DataFrame(rows).to_csv(path, sep="\t", index=False)
    return path


def test_parameters_come_from_the_cohort_statistics_when_present(tmp_path):
    means = {"cor_medial_mm": 21.0, "cor_inferior_mm": 4.0, "prolongation_axial_mm": 13.5,
             "prolongation_lateral_mm": 9.25}
    path = _statistics(tmp_path / "statistics.tsv", means)
    params, source = ss.rtsa_parameters(_cfg()["parameters"], path)
    assert params == means
    assert "cohort means" in source and str(path) in source


def test_parameters_fall_back_to_the_config_and_say_so(tmp_path):
    params, source = ss.rtsa_parameters(_cfg()["parameters"], tmp_path / "absent.tsv")
    assert params == FIXED
    assert "fixed" in source and "not available" in source
    params, source = ss.rtsa_parameters(_cfg()["parameters"], None)
    assert params == FIXED


def test_fixed_source_ignores_the_statistics_and_cohort_source_requires_them(tmp_path):
    path = _statistics(tmp_path / "statistics.tsv", {k: 1.0 for k in FIXED})
    cfg = _cfg()["parameters"]
    assert ss.rtsa_parameters({**cfg, "source": "fixed"}, path)[0] == FIXED
    with pytest.raises(InputDataError, match="does not exist"):
        ss.rtsa_parameters({**cfg, "source": "cohort"}, tmp_path / "absent.tsv")


def test_statistics_without_a_parameter_row_is_an_error_naming_it(tmp_path):
    path = _statistics(tmp_path / "statistics.tsv", {"cor_medial_mm": 1.0, "cor_inferior_mm": 2.0,
                                                     "prolongation_axial_mm": 3.0})
    with pytest.raises(InputDataError, match="prolongation_lateral_mm"):
        ss.rtsa_parameters(_cfg()["parameters"], path)


def test_grid_values_and_names():
    assert ss.grid_values({"start": -10, "stop": 40, "step": 5}).tolist() == list(range(-10, 41, 5))
    assert ss.grid_values({"start": 0, "stop": 1, "step": 0.3}).tolist() == pytest.approx([0, 0.3, 0.6, 0.9])
    assert ss.grid_state(-2.5, 0.0) == "grid_p-2.5_l0"
    with pytest.raises(ValueError, match="must contain 0"):
        ss.grid_spec(_cfg(safe_zone={**_cfg()["safe_zone"], "lateral_mm": {"start": 5, "stop": 15, "step": 5}}))


def test_states_carry_the_parameters_into_their_edits():
    states = ss.define_states(_cfg(), FIXED, "test source")
    assert {"no_rc", "rtsa", "fig107_a", "fig107_b", "grid_reference"} <= set(states)
    grid = [s for s in states.values() if s["kind"] == "grid"]
    assert len(grid) == 4 * 3
    rtsa = {e["type"]: e for e in states["rtsa"]["edits"]}
    assert rtsa["shift_cor"]["medial_mm"] == 19.9 and rtsa["shift_cor"]["inferior_mm"] == 6.2
    assert rtsa["displace_humerus"] == {"type": "displace_humerus", "axial_mm": 15.2, "lateral_mm": 11.8}
    assert rtsa["remove_muscles"]["muscles"] == ["Subscapularis_S", "Supraspinatus_A", "BIC_long"]
    assert states["no_rc"]["edits"] == [{"type": "remove_muscles", "muscles": ["Subscapularis_S", "Supraspinatus_A",
                                                                               "BIC_long"]}]
    assert states["grid_reference"]["edits"] == []
    assert states["fig107_b"]["prolongation_axial_mm"] == 15.2 and states["fig107_a"]["prolongation_axial_mm"] == 0
    g = states["grid_p-10_l10"]
    assert {e["type"]: e for e in g["edits"]}["displace_humerus"]["axial_mm"] == -10.0
    table = ss.states_table(states)
    assert ss.state_edits(table, "rtsa") == states["rtsa"]["edits"]
    assert table.loc[table["state"] == "rtsa", "parameter_source"].iat[0] == "test source"
    with pytest.raises(InputDataError, match="no model state"):
        ss.state_edits(table, "nonexistent")


def test_states_table_round_trips_through_tsv(tmp_path):
    from rtsa.io.tables import read_tsv, write_tsv

    table = ss.states_table(ss.define_states(_cfg(), FIXED, "x"))
    round_trip(surgery_targets.STATES, table, tmp_path / "tables")  # its contract
    write_tsv(table, tmp_path / "states.tsv")
    back = read_tsv(tmp_path / "states.tsv")
    assert ss.state_edits(back, "grid_p20_l-10") == json.loads(table.set_index("state").loc["grid_p20_l-10", "edits"])


def _grid(load_fn, ref=100.0, prol=(-10, 0, 10, 20, 30), lat=(-10, 0, 10)):
    rows = []
    for p in prol:
        for lt in lat:
            rows.append({"kind": "grid", "state": ss.grid_state(p, lt), "prolongation_axial_mm": p,
                         "prolongation_lateral_mm": lt, "motion": "abduction", "angle_deg": 90.0, "mode": "active",
                         "x": 90.0, "R_N": load_fn(p, lt), "converged": True})
    rows.append({"kind": "grid_reference", "state": "grid_reference", "prolongation_axial_mm": 0,
                 "prolongation_lateral_mm": 0, "motion": "abduction", "angle_deg": 90.0, "mode": "active",
                 "x": 90.0, "R_N": ref, "converged": True})
    return pd.DataFrame(rows)


def test_safe_zone_interpolates_the_crossing_and_picks_the_best_lateralisation():
    # load rises with prolongation and falls with lateralisation: crossing at p = 10 + 5 * lat / 10
    grid = _grid(lambda p, lt: 100.0 + 2.0 * (p - 10.0) - 1.0 * lt)
    sz = sl.safe_zone(grid).iloc[0]
    assert sz["anatomical_R_N"] == 100.0
    assert sz["largest_prolongation_lat0_mm"] == pytest.approx(10.0)
    assert sz["best_lateral_mm"] == 10.0
    assert sz["largest_prolongation_best_mm"] == pytest.approx(15.0)
    assert sz["note_lat0"] == "interpolated crossing"


def test_safe_zone_flags_a_safe_set_that_is_not_contiguous():
    # unsafe at -10, safe from 0 to 10, unsafe above: the largest is still the crossing above 10
    grid = _grid(lambda p, lt: 150.0 if p < 0 else 100.0 + 2.0 * (p - 10.0))
    sz = sl.safe_zone(grid).iloc[0]
    assert sz["largest_prolongation_lat0_mm"] == pytest.approx(10.0)
    assert "smaller prolongations are above" in sz["note_lat0"]


def test_safe_zone_edges():
    all_safe = sl.safe_zone(_grid(lambda p, lt: 50.0)).iloc[0]
    assert all_safe["largest_prolongation_lat0_mm"] == 30.0
    assert "largest prolongation" in all_safe["note_lat0"]
    assert all_safe["best_lateral_mm"] == 0.0  # ties -> smallest |lateralisation|
    none_safe = sl.safe_zone(_grid(lambda p, lt: 500.0)).iloc[0]
    assert np.isnan(none_safe["largest_prolongation_lat0_mm"]) and np.isnan(none_safe["best_lateral_mm"])


def _load(trial, mode, x, r):
    r = np.asarray(r, float)
    return pd.DataFrame({"trial": trial, "mode": mode, "x": x, "shoulder_elv_deg": x, "arm_elevation_deg": x,
                         "cor_displacement_mm": 0.0, "R_N": r, "Rx_N": r * 0.1, "Ry_N": -r * 0.5, "Rz_N": -r * 0.8,
                         "converged": True})


def test_comparison_merges_on_x_and_summarises():
    x = np.arange(20.0, 91.0)
    before = _load("abd01", "active", x, 100 + x)
    after = _load("abd01", "active", x[5:], 2 * (100 + x[5:]))
    comp = sl.compare_loads(before, after, "abduction", "rtsa")
    assert len(comp) == len(x) and comp["R_N_after"].isna().sum() == 5
    assert comp["R_ratio"].dropna().to_numpy() == pytest.approx(2.0)
    summ = sl.comparison_summary(comp, [30, 90, 120], TOLERANCE).set_index("at")
    assert summ.loc["x=90", "R_before_N"] == 190 and summ.loc["x=90", "R_after_N"] == 380
    assert summ.loc["x=30", "change_pct"] == pytest.approx(100.0)
    assert "x=120" not in summ.index  # no frame near 120 deg
    shrug = sl.comparison_summary(sl.compare_loads(before, after, "shrug", "rtsa"), [30],
                                  TOLERANCE).set_index("at")
    assert list(shrug.index) == ["peak", "mean"]  # shrug's x is a displacement, not an angle


def test_repository_config_section_is_valid(root, repo_config):
    import jsonschema

    schema = yaml.safe_load((root / "config" / "schema" / "surgery.schema.yaml").read_text())
    cfg = repo_config["surgery"]
    jsonschema.Draft202012Validator(schema).validate(cfg)
    bad = json.loads(json.dumps(cfg))
    bad["safe_zone"]["prolongation_mm"]["step"] = 0
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.Draft202012Validator(schema).validate(bad)
    p, lat = ss.grid_spec(cfg)
    assert 0.0 in lat and len(p) >= 2


def test_captions_of_the_stage_render_with_the_repository_config(root, repo_config):
    from types import SimpleNamespace

    import jinja2
    from docutils.core import publish_parts

    cfg = repo_config
    env = jinja2.Environment(undefined=jinja2.StrictUndefined)
    stems = [f.stem for f in figure_registry.figures(cfg) if f.stage == "surgery"]
    assert len(stems) == 17 and stems[0].startswith("fig91_") and stems[-1].startswith("fig107_")
    files = sorted((root / "workflow" / "report").glob("surgery_*.rst"))
    files += [root / "workflow" / "report" / f"fig{n}.rst" for n in range(91, 108)]
    for f in files:
        out = env.from_string(f.read_text()).render(snakemake=SimpleNamespace(config=cfg))
        assert "{{" not in out, f
        publish_parts(out, writer="html", settings_overrides={"report_level": 2, "halt_level": 2})
