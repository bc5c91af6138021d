"""End to end: the msk stage on three trials, two muscle models, six frames per trial."""

from __future__ import annotations

import copy

import pytest

from conftest import copy_workflow, figure_file, run_snakemake
from rtsa.msk import targets as MSK

pytestmark = pytest.mark.workflow


def _config(repo_config):
    cfg = copy.deepcopy(repo_config)
    m = cfg["msk"]
    m["trials"] = {"abd01": "abduction", "flx01": "flexion", "shrug01": "shrug"}
    m["models"] = ["thelen", "mclean"]
    m["max_frames"] = 6
    return cfg


def test_stage_runs_and_reports_every_frame(repo_config, tmp_path):
    wd = copy_workflow(tmp_path / "wf", _config(repo_config))
    targets = [MSK.SUMMARY, MSK.TAB08, figure_file("fig82_msk_load_models_abduction"),
               figure_file("fig87_msk_muscle_forces_shrug", "pdf"), figure_file("fig65_msk_thelen_force_length", "pdf")]
    run_snakemake(wd, *targets)
    summary = MSK.SUMMARY.under(wd).read()
    assert len(summary) == 3 * 2 * 2 and (summary["frames"] == 6).all()
    assert (summary["converged"] + summary["not_converged"] == summary["frames"]).all()
    t = MSK.LOAD.format(state="anatomical", model="thelen", trial="abd01", mode="active").under(wd).read()
    assert {"R_N", "Rx_N", "Ry_N", "Rz_N", "converged", "residual_Nm", "a:DeltoideusScapula_M"} <= set(t.columns)
    for rel in ("logs/msk/geometry/anatomical/abd01.log", "benchmarks/msk/load/anatomical/shrug01.tsv"):
        assert (wd / rel).stat().st_size > 0, rel
    # one load job per trial solved both models
    log = (wd / "logs/msk/load/anatomical/abd01.log").read_text()
    assert "abd01 thelen active" in log and "abd01 mclean passive" in log
    motions = MSK.TAB08.under(wd).read()
    assert list(motions["x_axis"]) == ["arm_elevation", "arm_elevation", "cor_displacement"]


def test_missing_model_stops_the_run_at_start(repo_config, tmp_path):
    cfg = _config(repo_config)
    cfg["data"]["msk"]["model_dir"] = str(tmp_path / "nowhere")
    wd = copy_workflow(tmp_path / "wf", cfg)
    proc = run_snakemake(wd, "-n", check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert "TSM_subject_noWeight.osim is missing" in out and "abd01" in out
    assert "thoracoscapular" in out and "CC BY 4.0" in out
