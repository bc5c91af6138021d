"""One shoulder end to end through the library: demo files -> method -> truth (small settings),
the virtual surgery (head removed in silico: change ~ 0), and the demo cohort's calibration."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from conftest import geometry_run_kw, geometry_settings, project_config
from rtsa.demo.cohort import draw_geometry_cohort
from rtsa.demo.generate import generate_geometry
from rtsa.geometry.pipeline import checked_sheet, run_shoulder
from rtsa.geometry.shoulder import OUTPUT_COLUMNS


def demo_config(**override) -> dict:
    # the analytic anatomy: fast, and calibrated for the tolerances below (tests/test_demo_geometry.py tests the opensim one)
    return {**project_config()["demo"]["geometry"], "anatomy": "analytic", **override}


SMALL = dict(rotation_increment_deg=10.0, magnification_range_pct=(5.0, 20.0), magnification_step_pct=1.0)


@pytest.fixture(scope="module")
def one_shoulder(tmp_path_factory):
    out = tmp_path_factory.mktemp("geo")
    generate_geometry(demo_config(only_shoulders=["G02"]), 20191204, out)
    sheet = checked_sheet(out / "shoulders.tsv", plausibility=project_config()["plausibility"])
    truth = pd.read_csv(out / "ground_truth.tsv", sep="\t").set_index("shoulder_id")
    return sheet.iloc[0].to_dict(), truth.loc["G02"]


def test_demo_files_of_a_shoulder(one_shoulder):
    row, truth = one_shoulder
    assert row["shoulder_id"] == "G02" and row["exclude"] == "no"
    for c in ("ct", "preop_radiograph", "postop_radiograph", "preop_segmentation", "postop_segmentation"):
        assert __import__("pathlib").Path(row[c]).exists(), c
    assert truth["magnification_preop_pct"] > 0


def test_one_shoulder_recovers_the_truth(one_shoulder):
    row, truth = one_shoulder
    res, mesh = run_shoulder(row, ".", geometry_settings(**SMALL), **geometry_run_kw())
    json.dumps(res)  # serialisable as geometry.json
    assert res["converged"] and res["n_views"] == 36
    assert mesh.is_watertight and len(mesh.vertices) <= 10_000
    err = {c: res["results"][c] - truth[c] for c in OUTPUT_COLUMNS}
    assert abs(err["cor_medial_mm"]) < 1.5 and abs(err["cor_inferior_mm"]) < 1.5, err
    assert abs(err["prolongation_axial_mm"]) < 3.0 and abs(err["prolongation_lateral_mm"]) < 3.0, err
    assert res["preop_fit"]["magnification_pct"] == pytest.approx(truth["magnification_preop_pct"], abs=1.5)
    assert res["clavicle_fit"]["mutual_magnification"] == pytest.approx(truth["clavicle_ratio"], abs=0.015)
    # d_T = d_COR + d_H
    r = res["results"]
    assert r["change_total_mm"] == pytest.approx(np.hypot(r["change_medial_mm"], r["change_inferior_mm"]))


def test_virtual_surgery_gives_no_change(one_shoulder):
    from rtsa.verification.virtual_surgery import cut_config, run_virtual_surgery

    row, _ = one_shoulder
    out = run_virtual_surgery(row, ".", geometry_settings(**SMALL), "A",
                              cut=cut_config(project_config()["verification"]), **geometry_run_kw())
    res = out["result"]
    assert res is not None, out["record"]["flag"]
    assert res["settings"]["virtual_surgery"] is True
    r = res["results"]
    assert r["cor_medial_mm"] == 0 and r["cor_inferior_mm"] == 0
    assert r["change_total_mm"] < 3.0, r


def test_demo_cohort_structure():
    cfg = demo_config()
    df = draw_geometry_cohort(cfg, np.random.default_rng([20191204, 2]))
    inc = df[~df.flagged]
    assert len(df) == 35 and df.patient_id.nunique() == 34 and df.flagged.sum() == 3
    assert len(inc) == 32 and inc.patient_id.nunique() == 31
    assert inc.drop_duplicates("patient_id").sex.value_counts().to_dict() == {"F": 20, "M": 11}
    # indications per patient before exclusions, and six groups left after them
    assert df.drop_duplicates("patient_id").indication.value_counts().to_dict() == cfg["indication_counts"]
    assert inc.indication.nunique() == 6
    assert inc.surgeon.value_counts().to_dict() == cfg["surgeon_counts_included"]
    m = inc.groupby("sex").true_prolongation_axial_mm.mean()
    assert m["F"] - m["M"] == pytest.approx(16.44 - 12.02, abs=0.5)
    e = inc.groupby("glenosphere").true_prolongation_axial_mm.mean()
    assert e["eccentric"] > e["concentric"] + 2
    assert inc.true_cor_medial_mm.mean() == pytest.approx(19.9) and inc.true_cor_medial_mm.std() == pytest.approx(7.9)


def test_stl_in_place_of_ct(one_shoulder, tmp_path):
    from rtsa.geometry.pipeline import load_humerus
    from rtsa.io.ct import write_stl

    row, _ = one_shoulder
    mesh = load_humerus(row["ct"], threshold_hu=geometry_run_kw()["threshold_hu"], n_nodes=3000, stl_orientation="rotate")
    stl = write_stl(mesh, tmp_path / "humerus.stl")
    again = load_humerus(stl, threshold_hu=geometry_run_kw()["threshold_hu"], n_nodes=None, stl_orientation="rotate")
    assert again.is_watertight and len(again.vertices) == len(mesh.vertices)
    assert np.allclose(again.bounds, mesh.bounds, atol=1e-3)
