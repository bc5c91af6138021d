"""End to end: the patients stage on two demo shoulders and a tiny safe-zone grid, in a copy of the
workflow: one shoulder re-measured re-solves that shoulder only, and a shoulder's solve equals a
model state built by hand with the same edits (docs/patients.md)."""

from __future__ import annotations

import json
import re

import numpy as np
import pandas as pd
import pytest

from conftest import copy_workflow, load_config, run_snakemake
from rtsa import source
from rtsa.geometry import targets as GEO
from rtsa.patients import targets as PAT

pytestmark = pytest.mark.workflow

IDS = ["G02", "G05"]


def _config():
    cfg = load_config()
    cfg["demo"]["geometry"]["only_shoulders"] = IDS
    cfg["demo"]["geometry"]["anatomy"] = "analytic"  # fast (as the geometry workflow test)
    cfg["geometry"].update(rotation_increment_deg=10.0, magnification_range_pct=[5.0, 20.0],
                           magnification_step_pct=1.0)
    s = cfg["surgery"]
    s["parameters"]["source"] = "fixed"  # two shoulders make no cohort statistics worth the name
    s["safe_zone"]["prolongation_mm"] = {"start": 0.0, "stop": 40.0, "step": 20.0}
    s["safe_zone"]["lateral_mm"] = {"start": -20.0, "stop": 20.0, "step": 20.0}
    return cfg


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    wd = copy_workflow(tmp_path_factory.mktemp("patients") / "wf", _config())
    run_snakemake(wd, PAT.LOADS)
    return wd


def dry_run(wd, *args):
    proc = run_snakemake(wd, "-n", *args, quiet=False)
    return proc.stdout + proc.stderr


def test_tables(small_run):
    loads = PAT.LOADS.under(small_run).read()
    cfg = _config()
    angles = cfg["surgery"]["safe_zone"]["angles_deg"]
    assert sorted(loads["shoulder_id"].unique()) == IDS
    assert len(loads) == len(IDS) * 2 * len(angles) * 2  # shoulders x motions x angles x modes
    geo = json.loads((small_run / GEO.SHOULDER_JSON.format(shoulder="G05")).read_text())["results"]
    g05 = loads[loads["shoulder_id"] == "G05"]
    assert np.allclose(g05["prolongation_axial_mm"], geo["prolongation_axial_mm"], rtol=1e-5)
    assert np.allclose(g05["cor_medial_mm"], geo["cor_medial_mm"], rtol=1e-5)
    assert (loads["inside"] == (loads["R_N"] <= loads["anatomical_R_N"])).all()
    comp = PAT.EXACT_VS_GRID.under(small_run).read()
    assert len(comp) == len(loads)
    summary = PAT.SUMMARY.under(small_run).read()
    assert summary["n_outside"].sum() == (~loads["inside"]).sum()


def test_rerun_one_patient_resolves_that_patient_only(small_run):
    assert "Nothing to be done" in dry_run(small_run, PAT.LOADS)
    seg = small_run / source.DEMO_GEOMETRY_SHOULDERS / "G05" / "postop.csv"
    df = pd.read_csv(seg)
    df.loc[3, "X"] += 0.5  # the operator moved one click: the shoulder is re-measured
    df.to_csv(seg, index=False)
    out = dry_run(small_run, PAT.LOADS)
    jobs = {}  # rule -> {shoulder: reason} of every planned job with a shoulder wildcard
    for block in re.split(r"\n\s*rule ", out)[1:]:
        shoulder = re.search(r"wildcards: shoulder=(\w+)", block)
        if shoulder:
            reason = re.search(r"reason: ([^\n]+)", block)
            jobs.setdefault(block.split(":")[0], {})[shoulder.group(1)] = reason.group(1) if reason else ""
    assert {rule: set(v) for rule, v in jobs.items()} == {"geometry_shoulder": {"G05"}, "patients_shoulder": {"G05"}}
    assert re.search(r"patients_shoulder\s+1\b", out) and re.search(r"patients_tables\s+1\b", out)
    assert "shoulder=G02" not in out
    # re-solved because the shoulder's geometry is re-measured (its geometry.json), nothing else
    assert GEO.SHOULDER_JSON.format(shoulder="G05") in jobs["patients_shoulder"]["G05"]


def test_one_patient_equals_a_hand_built_state(small_run):
    from rtsa.msk import ModelState, export_state_trial, solve_load
    from rtsa.msk import targets as MSK
    from rtsa.surgery import register_edits

    register_edits()  # the RTSA edit types; the state below is written out by hand
    cfg = _config()
    s, m = cfg["surgery"], cfg["msk"]
    geo = json.loads((small_run / GEO.SHOULDER_JSON.format(shoulder="G05")).read_text())["results"]
    hand = ModelState("by_hand", [
        {"type": "remove_muscles", "muscles": list(s["removed_muscles"])},
        {"type": "shift_cor", "medial_mm": geo["cor_medial_mm"], "inferior_mm": geo["cor_inferior_mm"]},
        {"type": "displace_humerus", "axial_mm": geo["prolongation_axial_mm"],
         "lateral_mm": geo["prolongation_lateral_mm"]},
    ])
    mine = PAT.SHOULDER_LOAD.format(shoulder="G05").under(small_run).read()
    mine = mine[mine["mode"] == "active"]
    tab9, tab10 = MSK.TAB09.under(small_run).read(), MSK.TAB10.under(small_run).read()
    for motion, trial in s["safe_zone"]["trials"].items():
        rows = mine[mine["trial"] == trial].sort_values("angle_deg")
        g = export_state_trial(MSK.model_file(cfg), hand, MSK.trial_file(cfg, trial), x_axis=MSK.x_axis(cfg, trial),
                               step=1.0,
                               at=rows["x"].tolist(), arm_bodies=m["arm_bodies"])
        res = solve_load(g, tab9, tab10, s["model"], m["muscle_models"], m["solver"], m["equilibrium_coordinates"],
                         m["arm_bodies"], modes=("active",))["active"].table
        assert np.allclose(res["x"], rows["x"], atol=1e-6)
        # equal within the solver's tolerance: activations converge to activation_tol, so every
        # muscle force to activation_tol x its F_max, and |R| to their sum
        tol = m["solver"]["activation_tol"] * tab9["f_max_N"].sum()
        diff = np.abs(res["R_N"].to_numpy() - rows["R_N"].to_numpy())
        assert diff.max() <= tol, (motion, diff, tol)


def test_with_the_uncertainty_stage_each_shoulder_gets_its_interval_job(small_run):
    overlay = small_run / "intervals.yaml"
    overlay.write_text("uncertainty: {in_document: true}\n")
    out = dry_run(small_run, PAT.LOADS, "--configfile", "config/config.yaml", str(overlay))
    planned = set(re.findall(r"rule patients_interval:.*?wildcards: shoulder=(\w+)", out, flags=re.S))
    assert planned == set(IDS)
    assert re.search(r"patients_interval\s+2\b", out) and "uncertainty_shoulder" in out
