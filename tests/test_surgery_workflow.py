"""End to end: the surgery stage on a tiny grid and a few frames, in a copy of the workflow."""

from __future__ import annotations

import pandas as pd
import pytest
from conftest import figure_file, run_snakemake

from rtsa.surgery import targets as SURG

pytestmark = pytest.mark.workflow

MEANS = {"cor_medial_mm": 18.0, "cor_inferior_mm": 5.0, "prolongation_axial_mm": 12.0,
         "prolongation_lateral_mm": 8.0}


def _tiny(config):
    config["figures"]["dpi"] = 72
    config["figures"]["formats"] = ["png"]
    config["msk"]["max_frames"] = 4
    s = config["surgery"]
    s["parameters"]["statistics"] = "inputs/cohort_statistics.tsv"  # a file no rule makes
    s["safe_zone"]["trials"] = {"abduction": "abd01"}
    s["safe_zone"]["prolongation_mm"] = {"start": 0.0, "stop": 20.0, "step": 20.0}
    s["safe_zone"]["lateral_mm"] = {"start": -10.0, "stop": 10.0, "step": 10.0}
    s["safe_zone"]["angles_deg"] = [30.0, 90.0]
    config["patients"]["posture"] = {"motion": "abduction", "angle_deg": 90.0, "mode": "active"}  # on this grid
    return config


def test_surgery_stage_runs_on_a_tiny_grid_with_the_cohort_means(workflow_copy, repo_config):
    wd = workflow_copy(_tiny(repo_config))
    (wd / "inputs").mkdir()
    pd.DataFrame([{"name": "descriptive", "groups": "all", "variable": k, "estimate": v} for k, v in MEANS.items()]
                 ).to_csv(wd / "inputs/cohort_statistics.tsv", sep="\t", index=False)
    figs = ["fig91_surgery_no_rc_abduction", "fig102_safe_zone_abduction_90deg",
            "fig107_surgery_muscle_forces_prolongation"]
    run_snakemake(wd, SURG.SAFE_ZONE, SURG.COMPARISON_SUMMARY, *[figure_file(f) for f in figs])
    states = SURG.STATES.under(wd).read().set_index("state")
    # the RTSA numbers flow from the statistics table, and the table says so
    assert states.loc["rtsa", "prolongation_axial_mm"] == 12.0 and states.loc["rtsa", "cor_medial_mm"] == 18.0
    assert "cohort means" in states.loc["rtsa", "parameter_source"]
    assert states.loc["grid_p20_l-10", "cor_inferior_mm"] == 5.0
    grid = SURG.GRID_LOAD.under(wd).read()
    assert set(grid["angle_deg"]) == {30.0, 90.0}
    assert len(grid) == (2 * 3 + 1) * 2 * 2  # (grid states + reference) x angles x modes
    sz = SURG.SAFE_ZONE.under(wd).read()
    assert len(sz) == 2 * 2 and (sz["anatomical_R_N"] > 0).all()
    # only the angles were exported for the grid states
    from rtsa.msk.io import load_geometry

    g = load_geometry(wd / SURG.GRID_ROW.format(prol="20", lat="0", trial="abd01"))
    assert g.n_frames == 2 and len(g.muscles) == 33 - 6
    comp = SURG.COMPARISON.format(state="rtsa").under(wd).read()
    assert set(comp["motion"]) == {"abduction", "flexion", "shrug"}
    for f in figs:
        assert (wd / figure_file(f)).stat().st_size > 1000
    assert (wd / "benchmarks/surgery/grid_load_abd01.tsv").exists()
