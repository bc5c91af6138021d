"""End to end: the geometry stage on two demo shoulders in a copy of the workflow, and the
re-run of one patient after its segmentation changed (docs/geometry.md)."""

from __future__ import annotations

import json
import re

import pandas as pd
import pytest

from conftest import copy_workflow, load_config, run_snakemake
from rtsa import source
from rtsa.geometry import targets as GEO

pytestmark = pytest.mark.workflow

IDS = ["G02", "G05"]


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    cfg = load_config()
    cfg["demo"]["geometry"]["only_shoulders"] = IDS
    cfg["demo"]["geometry"]["anatomy"] = "analytic"  # fast; the error bounds below are the analytic demo's
    cfg["geometry"].update(rotation_increment_deg=10.0, magnification_range_pct=[5.0, 20.0],
                           magnification_step_pct=1.0)
    cfg["figures"]["formats"] = ["png"]
    wd = copy_workflow(tmp_path_factory.mktemp("geometry") / "wf", cfg)
    run_snakemake(wd, GEO.COHORT, GEO.VALIDATION, GEO.FIGURE_INDEX)
    return wd


def dry_run(wd, *args):
    proc = run_snakemake(wd, "-n", *args, quiet=False)  # the planned jobs with their wildcards
    return proc.stdout + proc.stderr


def test_outputs(small_run):
    cohort = GEO.COHORT.under(small_run).read()
    assert list(cohort.columns) == GEO.COHORT.columns  # its contract (read() checks it too)
    assert sorted(cohort.shoulder_id) == IDS
    for s in IDS:
        res = json.loads((small_run / GEO.SHOULDER_JSON.format(shoulder=s)).read_text())
        assert res["shoulder_id"] == s and res["n_views"] == 36
        assert (small_run / GEO.SHOULDER_STL.format(shoulder=s)).stat().st_size > 10_000
        assert (small_run / GEO.SHOULDER_FIGURE.format(shoulder=s)).with_suffix(".png").stat().st_size > 10_000
        assert (small_run / "benchmarks/geometry" / f"{s}.tsv").exists()
    val = GEO.VALIDATION.under(small_run).read()
    mae = val.set_index("shoulder_id").loc["summary_mean_abs"]
    assert mae["cor_medial_mm_error"] < 1.5 and mae["prolongation_axial_mm_error"] < 3.0
    excl = GEO.EXCLUSIONS.under(small_run).read()
    assert list(excl.columns) == GEO.EXCLUSIONS.columns


def test_rerun_one_patient(small_run):
    assert "Nothing to be done" in dry_run(small_run, GEO.COHORT)
    seg = small_run / source.DEMO_GEOMETRY_SHOULDERS / "G05" / "postop.csv"
    df = pd.read_csv(seg)
    df.loc[3, "X"] += 0.5  # the operator moved one click
    df.to_csv(seg, index=False)
    out = dry_run(small_run, GEO.COHORT)
    assert set(re.findall(r"shoulder=(\w+)", out)) == {"G05"}
    assert re.search(r"geometry_shoulder\s+1\b", out) and re.search(r"geometry_cohort\s+1\b", out)
    assert "demo_geometry" not in out
    # --forcerun takes any number of values: put the target before it (or after "--")
    forced = dry_run(small_run, GEO.SHOULDER_JSON.format(shoulder="G02"), "--forcerun", "geometry_shoulder")
    assert set(re.findall(r"shoulder=(\w+)", forced)) == {"G02"}
