"""Virtual surgery (thesis 4.2.11, Tab. 2) on small synthetic shoulders, and the helpers that
build them (also used by tests/test_sensitivity_*.py).

A synthetic shoulder: a humerus surface (head sphere, tuberosity ellipsoid, shaft capsule;
marching cubes of their signed distance), its preoperative AP contour (convex hull of the
projected nodes after an arm rotation, at a known magnification, rotation and shift), a clavicle
outline, and a postoperative radiograph with the head resected, the humerus displaced by a known
d_H from a known COR, and the implant's edge points (humeral-component body and glenosphere anchor).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd
import pytest
import shapely
import trimesh
from skimage.measure import marching_cubes

from rtsa.geometry.shoulder import GeometrySettings, RadiographInput, measure_shoulder
from rtsa.io.tables import read_json, write_json
from rtsa.verification.selection import choose_shoulders, geometry_run, patient_labels
from rtsa.verification.virtual_surgery import (
    shoulder_job,
    virtual_settings,
    virtual_surgery_record,
    virtual_surgery_table,
)

SPACING = 0.136


def _sdf(p):
    head = np.linalg.norm(p, axis=-1) - 22.0
    a, b = np.array([6.0, 0, -10]), np.array([6.0, 0, -150])
    ab = b - a
    t = np.clip(((p - a) @ ab) / (ab @ ab), 0, 1)
    shaft = np.linalg.norm(p - (a + t[..., None] * ab), axis=-1) - 11.0
    tub = (np.linalg.norm((p - np.array([18.0, 6.0, -8.0])) / np.array([9.0, 8.0, 14.0]), axis=-1) - 1) * 8.0
    return np.maximum(np.minimum(np.minimum(head, shaft), tub), -140.0 - p[..., 2])


def synthetic_mesh(step: float = 2.5) -> trimesh.Trimesh:
    xs, ys, zs = np.arange(-30, 34, step), np.arange(-28, 30, step), np.arange(-144, 28, step)
    g = np.stack(np.meshgrid(xs, ys, zs, indexing="ij"), -1)
    v, f, _, _ = marching_cubes(_sdf(g), 0.0, spacing=(step,) * 3)
    return trimesh.Trimesh(v + [xs[0], ys[0], zs[0]], f, process=True)


def _rotz(deg):
    a = np.radians(deg)
    return np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])


def _sim(p, mag, gamma, t):
    g = np.radians(gamma)
    r = np.array([[np.cos(g), -np.sin(g)], [np.sin(g), np.cos(g)]])
    return (1 + mag / 100) * np.asarray(p) @ r.T + t


def _hull(p):
    return np.asarray(shapely.MultiPoint(p).convex_hull.exterior.coords)[:-1]


def _clavicle():
    s = np.linspace(0, 1, 40)
    ell = -14.0 - 85 * s  # side L: medial is -x
    sup = 34 + 6 * np.sin(np.pi * s) - 3 * s
    w = 11 + 4 * np.sin(np.pi * s * 0.8 + 0.4)
    return np.vstack([np.column_stack([ell, sup + w / 2]), np.column_stack([ell, sup - w / 2])[::-1]])


def synthetic_case(mesh, *, rot_pre=0.0, rot_post=30.0, mpre=12.0, mpost=12.5, gamma=2.0, cor=(-4.0, -3.0),
                   prolong=20.0, resect_mm=2.0):
    """(preop, postop, truth) for a left shoulder (lateral = +x, medial = -x), image mm."""
    v = np.asarray(mesh.vertices)
    clav = _clavicle()
    t_pre, t_post = np.array([120.0, -80.0]), np.array([110.0, -85.0])
    pre = RadiographInput(_sim(_hull((v @ _rotz(rot_pre).T)[:, [0, 2]]), mpre, 0, t_pre), _sim(clav, mpre, 0, t_pre))
    cor = np.asarray(cor, float)
    head_centre_post = cor + np.array([0.0, -prolong])  # where the head centre is after surgery
    # resection: the articular surface (nodes on the head sphere) is gone
    kept = v[np.linalg.norm(v, axis=1) > 22.0 + resect_mm]
    post_true = _hull((kept @ _rotz(rot_post).T)[:, [0, 2]] + head_centre_post)
    ts = np.linspace(8, 34, 5)[:, None]
    down, lat = np.array([0.0, -1.0]), np.array([1.0, 0.0])
    dm = np.array([-1.0, 0.05]) / np.hypot(1.0, 0.05)
    nm = np.array([-dm[1], dm[0]])
    t2 = np.linspace(8, 22, 5)[:, None]

    def s(p):
        return _sim(p, mpost, gamma, t_post)

    post = RadiographInput(s(post_true), s(clav), (s(cor + ts * down + 18.3 * lat), s(cor + ts * down - 18.3 * lat)),
                           (s(cor + t2 * dm + 4.5 * nm), s(cor + t2 * dm - 4.5 * nm)))
    truth = {"cor_medial_mm": -cor[0], "cor_inferior_mm": -cor[1],
             "change_total_mm": float(np.linalg.norm(head_centre_post))}
    return pre, post, truth


def cheap_settings(**kw) -> GeometrySettings:
    """Few views and magnifications: a test-sized run of the unchanged method."""
    base = dict(rotation_increment_deg=30.0, magnification_range_pct=(11.0, 13.0), magnification_step_pct=0.5,
                keep_views=2, mesh_nodes=None)
    base.update(kw)
    return GeometrySettings(**base)


def write_case_files(folder, n_shoulders: int = 3, *, excluded=()):
    """A geometry sheet with STL 'CT's, DICOM radiographs and Fiji-style CSVs (pixels)."""
    from rtsa.io.ct import write_stl
    from rtsa.io.dicom import write_radiograph
    import datetime as dt

    folder.mkdir(parents=True, exist_ok=True)
    mesh = synthetic_mesh()
    rows = []
    for i in range(n_shoulders):
        sid = f"T{i + 1:02d}"
        d = folder / "shoulders" / sid
        d.mkdir(parents=True, exist_ok=True)
        write_stl(mesh, d / "humerus.stl")
        pre, post, _ = synthetic_case(mesh, rot_pre=0.0, rot_post=30.0, prolong=15.0 + 3 * i)
        for name, r in (("preop", pre), ("postop", post)):
            write_radiograph(d / f"{name}.dcm", np.zeros((32, 32)), patient_id=f"TP{i + 1}", sex="F", age_years=70,
                             study_date=dt.date(2016, 1, 1), pixel_spacing_mm=SPACING)
            parts = [(0, r.humerus), (1, r.clavicle)]
            if r.component_edges is not None:
                parts += [(2, r.component_edges[0]), (3, r.component_edges[1]), (4, r.anchor_edges[0]),
                          (5, r.anchor_edges[1])]
            pts = np.vstack([p for _, p in parts])
            ctr = np.concatenate([[k] * len(p) for k, p in parts])
            pd.DataFrame({" ": np.arange(1, len(pts) + 1), "X": pts[:, 0] / SPACING, "Y": -pts[:, 1] / SPACING,
                          "Counter": ctr}).to_csv(d / f"{name}.csv", index=False)
        base = f"shoulders/{sid}"
        rows.append({"shoulder_id": sid, "patient_id": f"TP{i + 1}", "side": "L", "sex": "F", "age_years": 70,
                     "height_cm": 165, "weight_kg": 70, "indication": "CTA", "surgeon": "S1",
                     "glenosphere": "concentric", "ct": f"{base}/humerus.stl", "preop_radiograph": f"{base}/preop.dcm",
                     "postop_radiograph": f"{base}/postop.dcm", "preop_segmentation": f"{base}/preop.csv",
                     "postop_segmentation": f"{base}/postop.csv",
                     "exclude": "yes" if sid in excluded else "no",
                     "exclusion_reason": "test" if sid in excluded else ""})
    sheet = folder / "shoulders.tsv"
    pd.DataFrame(rows).to_csv(sheet, sep="\t", index=False)
    return sheet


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
                           settings=virtual_settings(cheap_settings()))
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
    from rtsa.verification.selection import select_job
    from rtsa.io.tables import write_tsv

    sel = select_job(sheet, 1, 7)
    write_tsv(sel, tmp_path / "selection.tsv")
    sid = sel.shoulder_id[0]
    run = geometry_run(CHEAP_CFG, root=sheet.parent)
    out = shoulder_job(sheet, tmp_path / "selection.tsv", sid, run)
    write_json(out, tmp_path / "s.json")
    back = read_json(tmp_path / "s.json")
    assert back["record"]["label"] == "A" and back["record"]["shoulder_id"] == sid
    assert back["result"]["settings"]["virtual_surgery"] is True
    assert 0.0 <= back["record"]["d_T_mm"] < 10.0
    t = virtual_surgery_table([back["record"]])
    assert t.loc[0, "d_T_mm_raw"] == pytest.approx(back["record"]["d_T_mm"])
    mean = t[t.row == "mean"].iloc[0]["d_T_mm"]
    assert mean == pytest.approx(back["record"]["d_T_mm"]) if back["record"]["converged"] else np.isnan(mean)
    other = next(s for s in ("T01", "T02") if s != sid)
    with pytest.raises(ValueError, match="not in the draw"):
        shoulder_job(sheet, tmp_path / "selection.tsv", other, run)
    with pytest.raises(ValueError, match="no shoulder 'T99' in the sheet"):
        shoulder_job(sheet, tmp_path / "selection.tsv", "T99", run)


def test_virtual_settings_only_switch_the_virtual_surgery_on():
    s = cheap_settings()
    v = virtual_settings(s)
    assert v.virtual_surgery and replace(v, virtual_surgery=False) == s


def test_a_virtual_surgery_the_method_cannot_run_is_a_flagged_row(tmp_path):
    from rtsa.verification.virtual_surgery import run_virtual_surgery

    sheet = write_case_files(tmp_path / "data", 1)
    row = pd.read_csv(sheet, sep="\t").iloc[0].to_dict()
    # a sphere band of 1e-6 mm holds one node: no sphere, no axis -> the method cannot run
    out = run_virtual_surgery(row, sheet.parent, cheap_settings(head_band_mm=1e-6), "A")
    assert out["result"] is None and out["record"]["flag"].startswith("failed")
    t = virtual_surgery_table([out["record"]])
    assert np.isnan(t.loc[0, "d_T_mm"]) and t[t.row == "mean"].iloc[0]["n"] == 0
    # a missing file is an input error that names the file, not a result
    row["preop_segmentation"] = "shoulders/T01/missing.csv"
    with pytest.raises(ValueError, match="missing.csv"):
        run_virtual_surgery(row, sheet.parent, cheap_settings(), "A")
