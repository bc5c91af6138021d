"""The bad-input catalogue (docs/reliability.md): every kind of bad input or fault ends as a clear
error naming the file (and the problem), or as a recorded exclusion with its reason - never as a
silent number in a results table. One parametrised case per catalogue row; the workflow test
at the end kills a run with SIGKILL during the geometry stage and checks the resumed tables."""

from __future__ import annotations

import datetime as dt
import os
import shutil
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from conftest import (ROOT, SNAKEMAKE, copy_workflow, film_spacing, measure_study_kw, msk_trial,
                      project_config, readings_kw, run_snakemake, synthetic_mesh)
from conftest import table as contract
from rtsa.errors import InputDataError

PLAUS = project_config()["plausibility"]
SPACING = 0.136
WIDTH_PX = 1.10 * 36.6 / SPACING  # a 10 % magnification
LAT = np.array([[100.0, 20.0], [100.0, 200.0], [100.0, 400.0]])
MED = LAT + [WIDTH_PX, 0.0]


# ------------------------------------------------------------------------------ magnification study
def _study(tmp: Path, *, sheet=None, annotation=None, dicom=None):
    """One image A (a 512 x 512 DICOM, a 10 % reading); the callables change the sheet row, write
    the annotation file or change the DICOM file. Returns (cohort, reasons by image_id)."""
    from rtsa.io.dicom import write_radiograph
    from rtsa.magnification.annotations import write_edge_annotation
    from rtsa.magnification.measure import cohort_table, measure_study

    dcm = tmp / "dicom" / "A.dcm"
    write_radiograph(dcm, np.zeros((512, 512)), patient_id="PA", sex="F", age_years=70,
                     study_date=dt.date(2015, 3, 1), **film_spacing())
    if dicom:
        dicom(dcm)
    row = {"image_id": "A", "patient_id": "PA", "sex": "F", "age": 70, "height_cm": 165, "weight_kg": 70,
           "file": "dicom/A.dcm"}
    if sheet:
        sheet(row)
    pd.DataFrame([row]).to_csv(tmp / "radiographs.tsv", sep="\t", index=False)
    csv = tmp / "annotations" / "A" / "main.csv"
    if annotation:
        csv.parent.mkdir(parents=True, exist_ok=True)
        annotation(csv)
    else:
        write_edge_annotation(csv, LAT, MED)
    s, per_image, excl = measure_study(tmp / "radiographs.tsv", tmp, tmp / "annotations", **measure_study_kw())
    cohort, excl = cohort_table(s, per_image, excl, "main", **readings_kw())
    return cohort, " | ".join(excl["reason"])


def _csv(text):
    return lambda p: p.write_text(text)


def _points(xy, counter=True):
    def write(p):
        df = pd.DataFrame({" ": np.arange(1, len(xy) + 1), "X": xy[:, 0], "Y": xy[:, 1]})
        if counter is True:
            df["Counter"] = [0] * (len(xy) // 2) + [1] * (len(xy) - len(xy) // 2)
        elif counter is not None:
            df["Counter"] = counter
        df.to_csv(p, index=False)
    return write


def _truncate(n_bytes):
    return lambda p: p.write_bytes(p.read_bytes()[:n_bytes])


def _strip_tags(*tags):
    def edit(p):
        import pydicom

        ds = pydicom.dcmread(p)
        for t in tags:
            if t in ds:
                delattr(ds, t)
        ds.save_as(p)
    return edit


ALTERNATING = np.array([LAT[0], MED[0], LAT[1], MED[1], LAT[2], MED[2]])

EXCLUDED = {  # case -> (study arguments, words of the recorded reason)
    "annotation_without_counter": (dict(annotation=_points(ALTERNATING, counter=None)), "no Counter column"),
    "points_in_mm": (dict(annotation=_points(np.vstack([LAT, MED]) * SPACING)), "outside the plausible range"),
    "point_outside_image": (dict(annotation=_points(np.vstack([LAT, MED]) + [0, 200])), "outside the image"),
    "height_in_metres": (dict(sheet=lambda r: r.update(height_cm=1.71)), "height 1.71 cm outside the plausible"),
    "negative_weight": (dict(sheet=lambda r: r.update(weight_kg=-70)), "weight -70 kg outside the plausible"),
    "age_250": (dict(sheet=lambda r: r.update(age=250)), "age 250 years outside the plausible"),
    "height_not_documented": (dict(sheet=lambda r: r.update(height_cm="")), "height not documented"),
    "flagged_in_sheet": (dict(sheet=lambda r: r.update(exclude="yes", exclusion_reason="rotation")), "rotation"),
    "truncated_radiograph": (dict(dicom=_truncate(200_000)), "truncated file"),
    "radiograph_not_dicom": (dict(dicom=lambda p: p.write_text("not a DICOM file\n")), "not a DICOM file"),
    "radiograph_without_spacing": (dict(dicom=_strip_tags("PixelSpacing", "ImagerPixelSpacing")),
                                   "missing DICOM tag(s): PixelSpacing, ImagerPixelSpacing"),
    "radiograph_without_rows": (dict(dicom=_strip_tags("Rows")), "missing DICOM tag(s): Rows"),
    "radiograph_without_pixel_data": (dict(dicom=_strip_tags("PixelData")), "no pixel data"),
    "one_point_on_an_edge": (dict(annotation=_points(np.vstack([LAT[:1], MED]), counter=[0, 1, 1, 1])),
                             "1 point(s) on the lateral edge"),
    "no_medial_edge": (dict(annotation=_points(LAT, counter=[0, 0, 0])), "no point on the medial edge"),
    "edges_not_parallel": (dict(annotation=_points(np.vstack([LAT, MED + [[0, 0], [40, 0], [80, 0]]]))),
                           "from parallel"),
    "unknown_counter_value": (dict(annotation=_points(np.vstack([LAT, MED]), counter=[0, 0, 0, 2, 2, 2])),
                              "Counter must be 0"),
    "non_numeric_coordinate": (dict(annotation=_csv(" ,X,Y,Counter\n1,a,3,0\n2,1,4,0\n")), "non-numeric"),
    "empty_annotation_file": (dict(annotation=_csv("")), "not a readable CSV"),
    "annotation_without_x": (dict(annotation=_csv(" ,Y,Counter\n1,3,0\n")), "missing column(s) X"),
}


@pytest.mark.parametrize("case", sorted(EXCLUDED))
def test_magnification_bad_input_is_a_recorded_exclusion(tmp_path, case):
    kwargs, words = EXCLUDED[case]
    cohort, reasons = _study(tmp_path, **kwargs)
    assert cohort.empty, f"{case}: a value entered the cohort"
    assert words in reasons
    assert "force=True" not in reasons


def test_the_unchanged_study_measures_ten_percent(tmp_path):
    cohort, reasons = _study(tmp_path)
    assert list(cohort["image_id"]) == ["A"] and reasons == ""
    assert cohort["magnification_pct"].iloc[0] == pytest.approx(10.0, abs=0.05)


SHEET_ERRORS = {  # sheet change -> words of the error naming radiographs.tsv
    "non_numeric_height": (lambda r: r.update(height_cm="tall"), "column height_cm is not a number"),
    "bad_sex": (lambda r: r.update(sex="X"), "sex must be F or M"),
    "missing_column": (lambda r: r.pop("weight_kg"), "missing column(s): weight_kg"),
    "empty_image_id": (lambda r: r.update(image_id=""), "empty image_id"),
}


@pytest.mark.parametrize("case", sorted(SHEET_ERRORS))
def test_bad_radiograph_sheet_is_an_error_naming_it(tmp_path, case):
    change, words = SHEET_ERRORS[case]
    with pytest.raises(InputDataError, match="radiographs.tsv") as err:
        _study(tmp_path, sheet=change)
    assert words in str(err.value)


def test_duplicate_image_id_is_an_error(tmp_path):
    from rtsa.io.sheets import read_radiograph_sheet

    row = {"image_id": "A", "patient_id": "P", "sex": "F", "age": 70, "height_cm": 165, "weight_kg": 70, "file": "a"}
    pd.DataFrame([row, row]).to_csv(tmp_path / "s.tsv", sep="\t", index=False)
    with pytest.raises(InputDataError, match=r"s.tsv: duplicate image_id: A"):
        read_radiograph_sheet(tmp_path / "s.tsv")


def test_missing_annotation_folder_is_an_error(tmp_path):
    from rtsa.magnification.annotations import list_annotations

    with pytest.raises(InputDataError, match="annotation folder not found"):
        list_annotations(tmp_path / "nowhere")


# ------------------------------------------------------------------------------ CT series, meshes
def _ct(folder, n=6):
    from rtsa.io.ct import write_ct_series

    write_ct_series(folder, np.zeros((n, 8, 8)), origin=(0, 0, 0), pixel_mm=0.8, slice_mm=1.5, patient_id="P",
                    sex="F", age_years=70, uid_seed="ct")
    return folder


def _move(path, z):
    import pydicom

    ds = pydicom.dcmread(path)
    ds.ImagePositionPatient = [0.0, 0.0, z]
    ds.save_as(path)


CT_ERRORS = {
    "missing_slice": (lambda f: (f / "slice_003.dcm").unlink(), "1 missing slice(s)"),
    "inconsistent_slice_spacing": (lambda f: _move(f / "slice_006.dcm", 5 * 1.5 + 0.7), "inconsistent slice spacing"),
    "duplicate_slice": (lambda f: shutil.copy(f / "slice_002.dcm", f / "slice_002_copy.dcm"), "duplicate slice"),
    "truncated_slice": (lambda f: _truncate(600)(f / "slice_004.dcm"), "slice_004.dcm"),
    "slice_without_position": (lambda f: _strip_tags("ImagePositionPatient")(f / "slice_002.dcm"),
                               "lacks DICOM tag ImagePositionPatient"),
    "too_few_slices": (lambda f: [(f / f"slice_00{k}.dcm").unlink() for k in range(1, 5)], "at least 3 needed"),
}


@pytest.mark.parametrize("case", sorted(CT_ERRORS))
def test_bad_ct_series_is_an_error_naming_it(tmp_path, case):
    from rtsa.io.ct import read_ct_series

    change, words = CT_ERRORS[case]
    folder = _ct(tmp_path / "ct")
    change(folder)
    with pytest.raises(InputDataError, match=str(tmp_path / "ct")) as err:
        read_ct_series(folder)
    assert words in str(err.value)
    if case == "inconsistent_slice_spacing":
        assert "missing" not in str(err.value)


@pytest.mark.parametrize("case", ["empty", "open", "not_stl"])
def test_bad_stl_is_an_error_naming_it(tmp_path, case):
    import trimesh

    from rtsa.io.ct import read_stl

    path = tmp_path / "humerus.stl"
    if case == "empty":
        path.write_bytes(b"\0" * 80 + b"\0\0\0\0")
    elif case == "open":
        box = trimesh.creation.box()
        trimesh.Trimesh(box.vertices, box.faces[:-2]).export(path, file_type="stl")
    else:
        path.write_text("solid nothing\nthis is not an stl\n")
    with pytest.raises(InputDataError, match="humerus.stl"):
        read_stl(path)


def _humerus_stl(tmp_path, rotation=None, name="humerus.stl"):
    from conftest import synthetic_mesh
    from rtsa.io.ct import write_stl

    mesh = synthetic_mesh()
    if rotation is not None:
        t = np.eye(4)
        t[:3, :3] = rotation
        mesh.apply_transform(t)
    return write_stl(mesh, tmp_path / name), mesh


Y_UP = np.array([[1.0, 0, 0], [0, 0, 1.0], [0, -1.0, 0]])  # z -> y: a y-up export
UPSIDE_DOWN = np.diag([1.0, -1.0, -1.0])


@pytest.mark.parametrize("rotation", [Y_UP, UPSIDE_DOWN, Y_UP @ UPSIDE_DOWN])
def test_misoriented_stl_is_rotated_with_a_log_line(tmp_path, rotation, caplog):
    import logging

    from rtsa.geometry.pipeline import load_humerus

    path, mesh = _humerus_stl(tmp_path)
    ref = load_humerus(path, threshold_hu=400.0, n_nodes=None, stl_orientation="rotate")
    bad, _ = _humerus_stl(tmp_path, rotation, "bad.stl")
    with caplog.at_level(logging.INFO, logger="rtsa.geometry.stl"):
        out = load_humerus(bad, threshold_hu=400.0, n_nodes=None, stl_orientation="rotate")
    assert "bad.stl" in caplog.text and "rotated" in caplog.text
    assert np.allclose(out.bounds[:, 2], ref.bounds[:, 2], atol=1e-4)  # long axis z, head at the top
    assert out.volume == pytest.approx(ref.volume, rel=1e-6) and out.is_watertight
    assert not caplog.text.count("humerus.stl")  # the well-oriented file is taken as it is


def test_misoriented_stl_is_refused_when_so_configured(tmp_path):
    from rtsa.geometry.pipeline import load_humerus

    bad, _ = _humerus_stl(tmp_path, Y_UP, "yup.stl")
    with pytest.raises(InputDataError, match=r"yup.stl: .*found long axis y, head at the \+y end"):
        load_humerus(bad, threshold_hu=400.0, n_nodes=None, stl_orientation="refuse")


def test_stl_whose_head_end_cannot_be_told_is_refused(tmp_path):
    import trimesh

    from rtsa.geometry.pipeline import load_humerus

    path = tmp_path / "rod.stl"
    trimesh.creation.cylinder(radius=10.0, height=120.0).export(path, file_type="stl")
    with pytest.raises(InputDataError, match="rod.stl: cannot tell the head end"):
        load_humerus(path, threshold_hu=400.0, n_nodes=None, stl_orientation="rotate")


def test_open_stl_in_the_ct_column_names_the_file_and_the_open_edges(tmp_path):
    import trimesh

    from rtsa.geometry.pipeline import load_humerus

    path, mesh = _humerus_stl(tmp_path)
    trimesh.Trimesh(mesh.vertices, mesh.faces[:-3]).export(path, file_type="stl")
    with pytest.raises(InputDataError, match=r"humerus.stl: STL surface is not closed: \d+ open"):
        load_humerus(path, threshold_hu=400.0, n_nodes=None, stl_orientation="rotate")


def _case_radiograph(tmp_path, unit, change=None):
    from conftest import write_case_files
    from rtsa.geometry.pipeline import load_radiograph

    write_case_files(tmp_path, n_shoulders=1)
    d = tmp_path / "shoulders" / "T01"
    if change is not None:
        df = pd.read_csv(d / "preop.csv")
        change(df)
        df.to_csv(d / "preop.csv", index=False)
    return load_radiograph(d / "preop.dcm", d / "preop.csv", postop=False, spacing_tag="PixelSpacing",
                           spacing_fallback=True, device_correction=1.0515, min_contour_points=8,
                           segmentation_unit=unit)


def test_segmentation_in_mm_gives_the_pixel_result(tmp_path):
    px = _case_radiograph(tmp_path / "px", "px")

    def to_mm(df):  # Fiji on the calibrated DICOM: X, Y times PixelSpacing
        df["X"] *= SPACING
        df["Y"] *= SPACING

    mm = _case_radiograph(tmp_path / "mm", "mm", to_mm)
    assert np.allclose(mm.humerus, px.humerus) and np.allclose(mm.clavicle, px.clavicle)


@pytest.mark.parametrize("unit,words", [("px", r"data row 3 .*X=-5, Y=\S+ px lies outside"),
                                        ("mm", "data row 1 .* mm = .* px lies outside")])
def test_segmentation_point_outside_the_image_is_an_error(tmp_path, unit, words):
    def outside(df):
        df.loc[2, "X"] = -5.0  # left of the image

    change = outside if unit == "px" else None  # pixel values read as mm fall outside the image
    with pytest.raises(InputDataError, match=f"preop.csv: point of {words}"):
        _case_radiograph(tmp_path, unit, change)


def test_unknown_segmentation_unit_in_the_sheet_is_an_error(tmp_path):
    from conftest import write_case_files
    from rtsa.geometry.pipeline import read_shoulder_sheet

    sheet = write_case_files(tmp_path, n_shoulders=2)
    df = pd.read_csv(sheet, sep="\t", dtype=str, keep_default_na=False)
    df["segmentation_unit"] = ["mm", "cm"]
    df.to_csv(sheet, sep="\t", index=False)
    with pytest.raises(InputDataError, match="shoulder_id T02: column segmentation_unit .* got 'cm'"):
        read_shoulder_sheet(sheet)


def test_sheet_segmentation_unit_overrides_the_config(tmp_path):
    from conftest import geometry_settings
    from rtsa.geometry.pipeline import segmentation_unit

    s = geometry_settings(segmentation_unit="px")
    assert segmentation_unit({"segmentation_unit": "mm"}, s) == "mm"
    assert segmentation_unit({"segmentation_unit": ""}, s) == "px" and segmentation_unit({}, s) == "px"


def test_exclusion_names_the_fit_its_iou_the_threshold_and_the_setting():
    from types import SimpleNamespace as NS

    from conftest import geometry_settings
    from rtsa.geometry.pipeline import cohort_tables
    from rtsa.geometry.shoulder import fit_problems

    s = geometry_settings()
    ok = NS(converged=True, fit=NS(iou=0.97))
    low = NS(converged=False, fit=NS(iou=0.781))
    msgs = fit_problems(ok, low, ok, s)
    assert len(msgs) == 1
    assert msgs[0].startswith("postoperative humerus fit: IoU 0.781 < 0.85 (geometry.min_iou_humerus)")
    assert "geometry.resection_rule" in msgs[0]
    assert fit_problems(ok, ok, NS(converged=False, fit=NS(iou=0.9)), s) == [
        "clavicle fit: the optimiser did not converge (IoU 0.900, threshold 0.8, geometry.min_iou_clavicle)"]
    sheet = pd.DataFrame([{"shoulder_id": "A", "patient_id": "P", "excluded": False, "exclusion_reason": ""}])
    _, excl = cohort_tables(sheet, {"A": {"converged": False, "not_converged": ["postoperative humerus"],
                                          "not_converged_detail": msgs}})
    assert excl["reason"].iloc[0] == "fit did not converge: " + msgs[0]


# ------------------------------------------------------------------------------ segmentations, implant
def test_self_intersecting_contour_is_an_error():
    from rtsa.geometry.overlap import check_contour

    bowtie = np.array([[0, 0], [10, 10], [10, 0], [0, 10]] * 3, float)
    with pytest.raises(InputDataError, match="seg.csv: humerus contour is self-intersecting"):
        check_contour(bowtie[:4].repeat(3, axis=0) + np.arange(12)[:, None] * 1e-3, "seg.csv", "humerus", 8)


def test_parallel_implant_edges_are_an_error():
    from rtsa.geometry.implant import intersect
    from rtsa.lines import Line

    a = Line(np.array([0.0, 0.0]), np.array([0.0, 1.0]))
    b = Line(np.array([5.0, 0.0]), np.array([np.sin(0.05), np.cos(0.05)]))
    with pytest.raises(InputDataError, match="post.csv: implant edge points give .*parallel axes"):
        intersect(a, b, min_angle_deg=10.0, path="post.csv")


def test_too_few_contour_points_is_an_error(tmp_path):
    from rtsa.geometry.segmentation import read_segmentation

    p = tmp_path / "pre.csv"
    pd.DataFrame({" ": range(1, 7), "X": [1, 2, 3, 4, 5, 6], "Y": [1, 3, 2, 5, 6, 8],
                  "Counter": [0, 0, 0, 1, 1, 1]}).to_csv(p, index=False)
    with pytest.raises(InputDataError, match="pre.csv"):
        read_segmentation(p, min_contour_points=8)


def test_segmentation_without_counter_is_an_error(tmp_path):
    from rtsa.geometry.segmentation import read_segmentation

    p = tmp_path / "pre.csv"
    pd.DataFrame({" ": [1, 2], "X": [1, 2], "Y": [1, 3]}).to_csv(p, index=False)
    with pytest.raises(InputDataError, match="pre.csv: missing column.*Counter"):
        read_segmentation(p, min_contour_points=8)


def test_geometry_sheet_implausible_height_is_a_recorded_exclusion(tmp_path):
    from conftest import write_case_files
    from rtsa.geometry.pipeline import checked_sheet, cohort_tables

    sheet = write_case_files(tmp_path, n_shoulders=2)
    df = pd.read_csv(sheet, sep="\t", dtype=str, keep_default_na=False)
    df.loc[0, "height_cm"] = "1.71"
    df.to_csv(sheet, sep="\t", index=False)
    checked = checked_sheet(sheet, plausibility=PLAUS)
    assert list(checked["excluded"]) == [True, False]
    _, excl = cohort_tables(checked, {})
    assert "height 1.71 cm outside the plausible range 120 to 220 cm" in excl["reason"].iloc[0]


def test_geometry_records_the_pixel_spacing_source(tmp_path):
    from conftest import write_case_files
    from rtsa.geometry.pipeline import load_radiograph

    write_case_files(tmp_path, n_shoulders=1)
    d = tmp_path / "shoulders" / "T01"
    rad = load_radiograph(d / "preop.dcm", d / "preop.csv", postop=False, spacing_tag="PixelSpacing",
                          spacing_fallback=True, device_correction=1.0515, min_contour_points=8,
                          segmentation_unit="px")
    assert rad.spacing_source == "PixelSpacing" and rad.spacing_mm == (SPACING, SPACING)
    src = (ROOT / "src" / "rtsa" / "geometry" / "pipeline.py").read_text()
    assert 'res["pixel_spacing"]' in src  # run_shoulder writes it into geometry.json


# ------------------------------------------------------------------------------ intermediate files
def test_a_failed_write_leaves_no_file_and_keeps_the_old_one(tmp_path):
    from rtsa.io.tables import atomic_path, write_tsv

    out = tmp_path / "cohort.tsv"
    write_tsv(pd.DataFrame({"a": [1]}), out)
    with pytest.raises(RuntimeError):
        with atomic_path(out) as tmp:
            tmp.write_text("a\n1\n2")  # half written
            raise RuntimeError("killed")
    assert out.read_text() == "a\n1\n" and sorted(p.name for p in tmp_path.iterdir()) == ["cohort.tsv"]


@pytest.mark.parametrize("writer", ["tsv", "json", "stl", "parquet_free", "figure"])
def test_every_writer_renames_a_complete_temporary_file(tmp_path, writer, monkeypatch):
    import rtsa.io.tables as tables

    renamed = []
    real = os.replace

    def spy(src, dst):
        renamed.append((Path(src).parent, Path(dst)))
        return real(src, dst)

    monkeypatch.setattr(tables.os, "replace", spy)
    if writer == "tsv":
        tables.write_tsv(pd.DataFrame({"a": [1]}), tmp_path / "t.tsv")
    elif writer == "json":
        tables.write_json({"a": 1}, tmp_path / "t.json")
    elif writer == "stl":
        from rtsa.io.ct import write_stl

        write_stl(synthetic_mesh(6.0), tmp_path / "t.stl")
    elif writer == "parquet_free":
        from rtsa.msk.io import write_sto

        write_sto(tmp_path / "t.sto", np.arange(3.0), ["q"], np.zeros((3, 1)))
    else:
        import matplotlib.pyplot as plt

        from rtsa.figures.style import save

        save(plt.figure(), tmp_path / "fig", {**project_config()["figures"], "dpi": 72})
    assert renamed and all(src == tmp_path for src, _ in renamed)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(dst.name for _, dst in renamed)


@pytest.mark.parametrize("kind", ["json", "tsv", "parquet"])
def test_truncated_intermediate_file_is_an_error_naming_it(tmp_path, kind):
    from rtsa.io.tables import read_json, read_tsv
    from rtsa.msk.io import load_geometry

    path = tmp_path / {"json": "geometry.json", "tsv": "cohort.tsv", "parquet": "abd01.parquet"}[kind]
    path.write_bytes({"json": b'{"shoulder_id": "G0', "tsv": b"", "parquet": b"PAR1\0\0"}[kind])
    reader = {"json": read_json, "tsv": read_tsv, "parquet": load_geometry}[kind]
    with pytest.raises(InputDataError, match=str(path)):
        reader(path)


# ------------------------------------------------------------------------------ kinematics
def _mot(tmp_path, header_in_degrees: str) -> Path:
    text = msk_trial("abd01").read_text().replace("inDegrees=yes", f"inDegrees={header_in_degrees}")
    out = tmp_path / "abd01_IK.mot"
    out.write_text(text)
    return out


def test_kinematics_in_degrees_labelled_radians_is_an_error_naming_file_and_column(tmp_path):
    from rtsa.msk.io import read_mot
    from rtsa.plausibility import check_coordinates

    ranges = {"shoulder_elv": (-0.78, 2.53)}  # the model's range [rad]
    for label, ok in (("yes", True), ("no", False)):
        mot = read_mot(_mot(tmp_path, label))
        v = mot.column("shoulder_elv")[:, None]
        values = np.radians(v) if mot.in_degrees else v
        if ok:
            check_coordinates(mot.path, ["shoulder_elv"], values, ranges, {"shoulder_elv": True}, 10.0)
        else:
            with pytest.raises(InputDataError, match=r"abd01_IK.mot: column shoulder_elv: .* outside the model's range"):
                check_coordinates(mot.path, ["shoulder_elv"], values, ranges, {"shoulder_elv": True}, 10.0)


@pytest.mark.parametrize("text,words", [("a\tb\n1\t2\n", "no 'endheader'"),
                                        ("endheader\ntime\tq\n0\tx\n", "non-numeric"),
                                        ("endheader\ntime\tq\n1\t0\n0\t0\n", "not strictly increasing")])
def test_bad_kinematics_file_is_an_error_naming_it(tmp_path, text, words):
    from rtsa.msk.io import read_mot

    (tmp_path / "t.mot").write_text(text)
    with pytest.raises(InputDataError, match="t.mot") as err:
        read_mot(tmp_path / "t.mot")
    assert words in str(err.value)


# ------------------------------------------------------------------------------ configuration
def _config_error(change) -> str:
    from rtsa.configcheck import ConfigError, check_config

    config = project_config()
    change(config)
    with pytest.raises(ConfigError) as err:
        check_config(config, ROOT / "config" / "schema")
    return str(err.value)


CONFIG_ERRORS = {
    "misspelt_key": (lambda c: c["magnification"].update(true_diameter=36.6), "'true_diameter' was unexpected"),
    "wrong_type": (lambda c: c["magnification"].update(true_diameter_mm="thirty-six"),
                   "magnification.true_diameter_mm = 'thirty-six': 'thirty-six' is not of type 'number'"),
    "missing_key": (lambda c: c["geometry"].pop("min_iou_humerus"), "'min_iou_humerus' is a required property"),
    "negative_step": (lambda c: c["geometry"].update(magnification_step_pct=-0.5), "geometry.magnification_step_pct"),
    "bad_enum": (lambda c: c["magnification"].update(spacing_tag="SpacingOfPixels"), "is not one of"),
    "outcome_not_a_column": (lambda c: c["cohort"].update(outcome="prolongation_axal_mm"),
                             f"cohort.outcome: 'prolongation_axal_mm' is not a column of {contract('geometry.COHORT')}"),
    "ttest_column_not_a_column": (lambda c: c["cohort"]["ttests"]["sex"].update(column="gender"),
                                  "cohort.ttests.sex.column: 'gender'"),
    "range_of_one_value": (lambda c: c["geometry"].update(magnification_range_pct=[10.0]),
                           "geometry.magnification_range_pct = [10.0]: must be 2 numbers or []"),
    "range_decreasing": (lambda c: c["geometry"].update(clavicle_ratio_range=[1.1, 0.9]), "must be increasing"),
    "demo_range_reversed": (lambda c: c["demo"]["geometry"].update(sid_mm=[1150.0, 1000.0]),
                            "demo.geometry.sid_mm = [1150.0, 1000.0]: must be increasing"),
    "plausibility_range_reversed": (lambda c: c["plausibility"].update(height_cm=[220, 120]),
                                    "plausibility.height_cm"),
    "grid_stop_below_start": (lambda c: c["surgery"]["safe_zone"]["prolongation_mm"].update(start=10.0, stop=-10.0),
                              "stop -10.0 is below start 10.0"),
    # a stage's own check (rtsa.<stage>.targets.config_problems), collected by rtsa.configcheck
    "figure_trial_not_a_trial": (lambda c: c["msk"]["figure_trial"].update(abduction="abd09"),
                                 "config msk.figure_trial.abduction: abd09 is not one of msk.trials"),
    "safe_zone_trial_of_another_motion": (lambda c: c["surgery"]["safe_zone"]["trials"].update(abduction="flx01"),
                                          "config surgery.safe_zone.trials.abduction: flx01 is a flexion trial"),
}


@pytest.mark.parametrize("case", sorted(CONFIG_ERRORS))
def test_config_error_is_concise_and_names_the_key(case):
    change, words = CONFIG_ERRORS[case]
    message = _config_error(change)
    assert words in message
    assert len(message.splitlines()) <= 4 and "$schema" not in message and "properties:" not in message


def test_snakefile_reports_a_config_error_in_a_few_lines(workflow_copy):
    config = project_config()
    config["geometry"]["magnification_range_pct"] = [10.0]
    proc = run_snakemake(workflow_copy(config, "bad_range"), "-n", check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0 and "geometry.magnification_range_pct = [10.0]" in out
    assert len(out.splitlines()) < 10


def test_missing_opensim_data_stop_only_targets_that_need_them(workflow_copy):
    config = project_config()
    config["data"]["msk"]["model_dir"] = "/nonexistent/msk"
    wd = workflow_copy(config, "no_msk")
    run_snakemake(wd, "-n", contract("magnification.STATISTICS"))
    proc = run_snakemake(wd, "-n", contract("msk.TAB09"), check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0 and "/nonexistent/msk/TSM_subject_noWeight.osim is missing" in out


# ------------------------------------------------------------------------------ SIGKILL and resume
# The run is killed at a point the test controls, whatever the machine's speed: one input of each
# chosen job is replaced by a named pipe (FIFO), so the job blocks reading it while every job
# that does not need it runs to the end. The test kills when exactly the chosen jobs are running
# (Snakemake's markers of the outputs being written, .snakemake/incomplete/) and nothing else can
# start, puts the file back, and resumes with the README's command after `--unlock`.
def _kill_config() -> dict:
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    cfg["demo"]["magnification"].update(n_images=12, n_independent_images=4, n_independent_observers=2)
    cfg["demo"]["geometry"]["only_shoulders"] = ["G02", "G04", "G05", "G06"]
    cfg["demo"]["geometry"]["anatomy"] = "analytic"  # fast
    cfg["geometry"].update(rotation_increment_deg=20.0, magnification_range_pct=[5.0, 20.0],
                           magnification_step_pct=2.0, mesh_nodes=3000)
    # four shoulders: the draws of stage 3 may not ask for more (checked when the run starts)
    cfg["verification"]["n_shoulders"] = min(cfg["verification"]["n_shoulders"], 4)
    cfg["sensitivity"]["n_shoulders"] = min(cfg["sensitivity"]["n_shoulders"], 4)
    return cfg


def _tables():
    from rtsa.geometry import targets as geo
    from rtsa.magnification import targets as mag

    return [geo.COHORT, geo.EXCLUSIONS, geo.SHEET, mag.PER_IMAGE, mag.EXCLUSIONS, mag.STATISTICS]


TABLES = _tables()
TARGETS = TABLES[:2] + TABLES[-1:]


def _running(wd: Path) -> set[str]:
    """The outputs Snakemake marks as being written (one marker per output of a running job,
    named by the output's path in URL-safe base64; left in place by a SIGKILL)."""
    import base64

    folder = wd / ".snakemake" / "incomplete"
    names = set()
    for marker in folder.iterdir() if folder.is_dir() else []:
        try:
            names.add(base64.urlsafe_b64decode(marker.name.encode()).decode())
        except (ValueError, UnicodeDecodeError):
            continue
    return {n for n in names if n.startswith("results/")}


@pytest.fixture(scope="module")
def kill_study(tmp_path_factory):
    """A small study (the demo's files copied out: both stages read configured data) and the
    tables of an uninterrupted run on it."""
    from rtsa import source

    base = tmp_path_factory.mktemp("kill")
    gen = copy_workflow(base / "gen", _kill_config())
    run_snakemake(gen, source.DEMO_MAGNIFICATION_SHEET, source.DEMO_GEOMETRY_SHEET)
    study = base / "study"
    shutil.copytree(gen / source.DEMO_MAGNIFICATION, study / "magnification")
    shutil.copytree(gen / source.DEMO_GEOMETRY, study / "geometry")
    cfg = _kill_config()
    cfg["data"]["magnification"]["sheet"] = str(study / "magnification" / "radiographs.tsv")
    cfg["data"]["geometry"]["sheet"] = str(study / "geometry" / "shoulders.tsv")
    clean = copy_workflow(base / "clean", cfg)
    run_snakemake(clean, *TARGETS)
    return study, cfg, clean


@pytest.mark.workflow
@pytest.mark.parametrize("blocked", [("geometry",), ("geometry", "magnification")],
                         ids=["one_geometry_job", "geometry_and_magnification_jobs"])
def test_sigkill_resumes_to_identical_tables(tmp_path, kill_study, blocked):
    """SIGKILL while G05's geometry job runs alone (every other job of the targets done), or while
    it and the magnification measurement run side by side (both cores busy); the run resumed with
    the README's command gives the tables of the uninterrupted one."""
    from rtsa.geometry import targets as geo
    from rtsa.io.tables import read_json
    from rtsa.magnification import targets as mag

    study, cfg, clean = kill_study
    pipes = {"geometry": study / "geometry" / "shoulders" / "G05" / "postop.csv",
             "magnification": sorted((study / "magnification" / "annotations").glob("*/main.csv"))[0]}
    chosen = {"geometry": {geo.SHOULDER_JSON.format(shoulder="G05"), geo.SHOULDER_STL.format(shoulder="G05")},
              "magnification": {mag.PER_IMAGE, mag.EXCLUSIONS, mag.COHORT}}
    # done before the kill when G05's job runs alone: every target's input that does not need G05
    others = [geo.SHOULDER_JSON.format(shoulder=s) for s in ("G02", "G04", "G06")] + [mag.STATISTICS]
    want = set().union(*(chosen[stage] for stage in blocked))
    saved = {}
    for stage in blocked:
        saved[stage] = pipes[stage].with_suffix(".saved")
        os.replace(pipes[stage], saved[stage])
        os.mkfifo(pipes[stage])
    wd = copy_workflow(tmp_path / "killed", cfg)
    # the README's command (its cores from the workflow profile)
    proc = subprocess.Popen([SNAKEMAKE, *TARGETS], cwd=wd, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        # a guard against a hang only: the wait ends on the run's state, not on time
        deadline = time.monotonic() + 3600
        while proc.poll() is None and time.monotonic() < deadline:
            settled = len(blocked) == 2 or all((wd / o).is_file() for o in others)
            if _running(wd) == want and settled:
                break
            time.sleep(0.2)
        assert proc.poll() is None, "the run ended before it could be killed"
        assert _running(wd) == want
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        for stage, path in saved.items():
            pipes[stage].unlink()
            os.replace(path, pipes[stage])
    assert _running(wd) == want  # what the kill interrupted
    assert not (wd / geo.COHORT).exists()
    # nothing truncated under an output's name: every geometry.json there is complete JSON
    for p in (wd / "results" / "geometry").glob("G*/geometry.json"):
        read_json(p)
    # the README's resume: `--unlock` once after a hard kill, then the same command
    run_snakemake(wd, "--unlock")
    run_snakemake(wd, *TARGETS)
    for table in TABLES:
        assert (wd / table).read_bytes() == (clean / table).read_bytes(), table


def test_a_folder_output_appears_whole_or_not_at_all(tmp_path):
    """Folder outputs are filled in a temporary folder and renamed into place at the end: a job
    that fails (or is killed) half-way leaves nothing under the output's name, nor its temporary
    folder once it failed."""
    from rtsa.io.tables import staged_folder

    out = tmp_path / "results" / "demo"
    with pytest.raises(RuntimeError), staged_folder(out, ["dicom", "radiographs.tsv"]) as tmp:
        (tmp / "dicom").mkdir()
        (tmp / "dicom" / "R001.dcm").write_bytes(b"x")
        raise RuntimeError("killed half-way")
    assert sorted(p.name for p in out.iterdir()) == []
    with pytest.raises(FileNotFoundError, match="wrote no radiographs.tsv"), \
            staged_folder(out, ["dicom", "radiographs.tsv"]) as tmp:
        (tmp / "dicom").mkdir()
    assert sorted(p.name for p in out.iterdir()) == []
    (out / "dicom").mkdir()
    (out / "dicom" / "old.dcm").write_bytes(b"old")
    with staged_folder(out, ["dicom", "radiographs.tsv"]) as tmp:
        (tmp / "dicom").mkdir()
        (tmp / "dicom" / "R001.dcm").write_bytes(b"x")
        (tmp / "radiographs.tsv").write_text("image_id\n")
        assert not (out / "radiographs.tsv").exists()  # nothing in place before the end
    assert sorted(p.relative_to(out).as_posix() for p in out.rglob("*")) == ["dicom", "dicom/R001.dcm",
                                                                             "radiographs.tsv"]


def test_every_rule_with_a_folder_output_stages_it():
    """Each rule that declares a ``directory()`` output writes it through ``staged_folder``."""
    import re

    found = 0
    for smk in (ROOT / "workflow" / "rules").glob("*.smk"):
        for block in re.split(r"\n(?=rule |checkpoint )", smk.read_text()):
            if "directory(" in block.split("script:")[0]:
                script = re.search(r'script:\s*\n\s*"\.\./scripts/([\w.]+)"', block)
                assert script, f"{smk.name}: a rule with a folder output has no script"
                assert "staged_folder" in (ROOT / "workflow" / "scripts" / script.group(1)).read_text(), script.group(1)
                found += 1
    assert found >= 4
