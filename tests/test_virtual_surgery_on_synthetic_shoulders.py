"""Virtual surgery (thesis 4.2.11, Tab. 2) on small synthetic shoulders (built by the helpers in
conftest.py, also used by tests/test_sensitivity_analyses.py and tests/test_verification_workflow.py)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from conftest import (
    cheap_settings,
    geometry_run,
    geometry_run_kw,
    load_config,
    round_trip,
    synthetic_case,
    synthetic_mesh,
    write_case_files,
)
from rtsa.geometry.shoulder import measure_shoulder
from rtsa.io.tables import read_json, write_json
from rtsa.verification.selection import choose_shoulders, patient_labels
from rtsa.verification.virtual_surgery import (
    cut_config,
    shoulder_job,
    virtual_settings,
    virtual_surgery_record,
    virtual_surgery_table,
)

CUT = cut_config(load_config()["verification"])  # the configured virtual cut
CHEAP_CFG = {"rotation_increment_deg": 30.0, "magnification_range_pct": [11.0, 13.0], "magnification_step_pct": 0.5,
             "keep_views": 2, "mesh_nodes": None}


@pytest.fixture(scope="module")
def mesh():
    return synthetic_mesh()


# ------------------------------------------------------------------------------------------


def test_tab2_summary_reproduces_the_thesis_mean_and_sd():
    """The thesis's Tab. 2 per-patient values -> its printed MEAN and SD rows (ddof = 1)."""
    thesis = {"A": (0.15, 1.18, 1.19), "B": (-0.65, 0.35, 0.74), "C": (-0.29, 1.87, 1.89),
              "D": (-2.16, -1.57, 2.67), "E": (-0.41, -1.50, 1.56)}
    recs = [{"label": k, "shoulder_id": k, "patient_id": k, "inferior_shift_mm": a, "medial_shift_mm": b,
             "d_T_mm": c, "converged": True, "flag": ""} for k, (a, b, c) in thesis.items()]
    t = virtual_surgery_table(recs)
    mean, sd = t[t.row == "mean"].iloc[0], t[t.row == "sd"].iloc[0]
    assert [round(mean[c], 2) for c in ("inferior_shift_mm", "medial_shift_mm", "d_T_mm")] == [-0.67, 0.07, 1.61]
    assert [round(sd[c], 2) for c in ("inferior_shift_mm", "medial_shift_mm", "d_T_mm")] == [0.88, 1.56, 0.73]
    assert list(t.label) == ["A", "B", "C", "D", "E", "MEAN", "SD"]


def test_tab2_leaves_a_non_converged_patient_out_of_the_summary():
    recs = [{"label": "A", "inferior_shift_mm": 1.0, "medial_shift_mm": 0.0, "d_T_mm": 1.0, "converged": True, "flag": ""},
            {"label": "B", "inferior_shift_mm": 3.0, "medial_shift_mm": 0.0, "d_T_mm": 3.0, "converged": True, "flag": ""},
            {"label": "C", "inferior_shift_mm": 50.0, "medial_shift_mm": 9.0, "d_T_mm": 51.0, "converged": False,
             "flag": "not converged: postoperative humerus"}]
    t = virtual_surgery_table(recs)
    c = t[t.label == "C"].iloc[0]
    assert np.isnan(c["d_T_mm"]) and c["d_T_mm_raw"] == 51.0 and "postoperative" in c["flag"]
    assert t[t.row == "mean"].iloc[0]["d_T_mm"] == pytest.approx(2.0)
    assert t[t.row == "mean"].iloc[0]["n"] == 2


def test_seeded_draw_takes_included_shoulders_only_and_is_reproducible():
    sheet = pd.DataFrame({"shoulder_id": [f"G{i:02d}" for i in range(1, 21)], "patient_id": [f"P{i}" for i in range(20)],
                          "side": "R", "glenosphere": "concentric", "excluded": [i % 4 == 0 for i in range(20)]})
    a = choose_shoulders(sheet, 5, 4211)
    b = choose_shoulders(sheet.sample(frac=1.0, random_state=1), 5, 4211)  # sheet order does not matter
    assert list(a.shoulder_id) == list(b.shoulder_id)
    assert list(a.label) == ["A", "B", "C", "D", "E"]
    assert a.shoulder_id.is_unique
    assert not set(a.shoulder_id) & set(sheet.loc[sheet.excluded, "shoulder_id"])
    draws = {tuple(choose_shoulders(sheet, 5, s).shoulder_id) for s in range(6)}
    assert len(draws) > 1  # the seed matters
    with pytest.raises(ValueError, match="15 included shoulder"):
        choose_shoulders(sheet, 16, 1)


def test_patient_labels_continue_after_z():
    assert patient_labels(28)[-3:] == ["Z", "AA", "AB"]


def test_virtual_surgery_gives_no_lengthening_on_a_synthetic_shoulder(mesh):
    pre, _, _ = synthetic_case(mesh)
    res = measure_shoulder(mesh, pre, None, side="L", glenosphere="concentric",
                           settings=virtual_settings(cheap_settings(), {**CUT, "virtual_cut": "neck_line"}))
    rec = virtual_surgery_record(res, "A")
    # no implant: the COR does not move, so d_T is the apparent displacement of the humerus alone
    assert res["results"]["cor_medial_mm"] == 0.0 and res["results"]["cor_inferior_mm"] == 0.0
    assert res["settings"]["virtual_surgery"] is True
    assert rec["converged"] == res["converged"] and (rec["flag"] == "") == res["converged"]
    # far below the 15-25 mm of a real RTSA (thesis Tab. 3-7); the exact value is the method's accuracy
    assert 0.0 <= rec["d_T_mm"] < 10.0
    assert rec["d_T_mm"] == pytest.approx(np.hypot(rec["inferior_shift_mm"], rec["medial_shift_mm"]))


def test_the_same_shoulder_with_a_real_displacement_is_not_a_zero(mesh):
    """Control: the method on a postoperative radiograph with a 20 mm displacement finds it, so the
    zero of the virtual surgery is not an artefact of the pipeline."""
    pre, post, truth = synthetic_case(mesh, prolong=20.0)
    res = measure_shoulder(mesh, pre, post, side="L", glenosphere="concentric", settings=cheap_settings())
    assert res["converged"]
    assert res["results"]["change_total_mm"] == pytest.approx(truth["change_total_mm"], abs=2.5)
    assert res["results"]["cor_medial_mm"] == pytest.approx(truth["cor_medial_mm"], abs=1.0)


def test_shoulder_job_reads_the_sheet_files_and_round_trips_json(tmp_path):
    sheet = write_case_files(tmp_path / "data", 2)
    from rtsa.io.tables import write_tsv
    from rtsa.verification import targets
    from rtsa.verification.selection import select_job

    sel = select_job(sheet, 1, 7)
    round_trip(targets.VER_SELECTION, sel, tmp_path)  # the draw's contract
    write_tsv(sel, tmp_path / "selection.tsv")
    sid = sel.shoulder_id[0]
    run = geometry_run(sheet.parent, **CHEAP_CFG)
    out = shoulder_job(sheet, tmp_path / "selection.tsv", sid, run, CUT)
    write_json(out, tmp_path / "s.json")
    back = read_json(tmp_path / "s.json")
    assert back["record"]["label"] == "A" and back["record"]["shoulder_id"] == sid
    assert back["result"]["settings"]["virtual_surgery"] is True
    assert 0.0 <= back["record"]["d_T_mm"] < 10.0
    t = virtual_surgery_table([back["record"]])
    round_trip(targets.VIRTUAL_SURGERY, t, tmp_path)  # Tab. 2's contract
    assert t.loc[0, "d_T_mm_raw"] == pytest.approx(back["record"]["d_T_mm"])
    mean = t[t.row == "mean"].iloc[0]["d_T_mm"]
    assert mean == pytest.approx(back["record"]["d_T_mm"]) if back["record"]["converged"] else np.isnan(mean)
    other = next(s for s in ("T01", "T02") if s != sid)
    with pytest.raises(ValueError, match="not in the draw"):
        shoulder_job(sheet, tmp_path / "selection.tsv", other, run, CUT)
    with pytest.raises(ValueError, match="no shoulder 'T99' in the sheet"):
        shoulder_job(sheet, tmp_path / "selection.tsv", "T99", run, CUT)


def test_virtual_settings_only_switch_the_virtual_surgery_on_and_set_the_configured_cut():
    s = cheap_settings()
    v = virtual_settings(s, CUT)
    assert v.virtual_surgery and v.virtual_cut == CUT["virtual_cut"]
    assert v.virtual_resection_depth == CUT["neck_resection_depth"]
    assert v.virtual_neck_shaft_angle_deg == CUT["neck_shaft_angle_deg"]
    unset = dict(virtual_surgery=False, virtual_cut=None, virtual_resection_depth=None, virtual_neck_shaft_angle_deg=None)
    assert replace(v, **unset) == s
    with pytest.raises(ValueError, match="verification.virtual_cut"):
        virtual_settings(s, {**CUT, "virtual_cut": "osteotomy"})


def test_a_virtual_surgery_the_method_cannot_run_is_a_flagged_row(tmp_path):
    from rtsa.verification.virtual_surgery import run_virtual_surgery

    sheet = write_case_files(tmp_path / "data", 1)
    row = pd.read_csv(sheet, sep="\t").iloc[0].to_dict()
    # a sphere band of 1e-6 mm holds one node: no sphere, no axis -> the method cannot run
    out = run_virtual_surgery(row, sheet.parent, cheap_settings(head_band_mm=1e-6), "A", cut=CUT, **geometry_run_kw())
    assert out["result"] is None and out["record"]["flag"].startswith("failed")
    t = virtual_surgery_table([out["record"]])
    assert np.isnan(t.loc[0, "d_T_mm"]) and t[t.row == "mean"].iloc[0]["n"] == 0
    # a missing file is an input error that names the file, not a result
    row["preop_segmentation"] = "shoulders/T01/missing.csv"
    with pytest.raises(ValueError, match="missing.csv"):
        run_virtual_surgery(row, sheet.parent, cheap_settings(), "A", cut=CUT, **geometry_run_kw())
