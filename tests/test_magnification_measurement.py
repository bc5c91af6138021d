"""Unit tests of the magnification measurement (thesis 4.1): lines, distances, eq. (1),
pixel spacing, annotation reading and the errors on bad input."""

from __future__ import annotations

import datetime as dt

import numpy as np
import pandas as pd
import pydicom
import pytest

from conftest import MIN_EDGE_POINTS, film_spacing, measure_study_kw, project_config, readings_kw, spacing_kw
from rtsa.errors import InputDataError, MissingTagError
from rtsa.magnification.annotations import read_edge_annotation, write_edge_annotation
from rtsa.io.dicom import read_radiograph, write_radiograph
from rtsa.io.sheets import read_radiograph_sheet
from rtsa.lines import angle_between_deg, fit_line
from rtsa.magnification.measure import cohort_table, edge_diameter, magnification_pct, measure_study, pixels_to_mm


def test_fit_line_vertical_and_tilted():
    vertical = fit_line([[3.0, 0.0], [3.0, 10.0], [3.0, 4.0]])
    assert abs(vertical.direction[0]) == pytest.approx(0.0, abs=1e-12)
    assert vertical.distance([[5.0, 7.0]])[0] == pytest.approx(2.0)
    t = np.radians(30)
    pts = np.array([[np.cos(t) * s, np.sin(t) * s] for s in (-4.0, 1.0, 9.0)])
    tilted = fit_line(pts)
    assert angle_between_deg(tilted, fit_line([[0, 0], [np.cos(t), np.sin(t)]])) == pytest.approx(0.0, abs=1e-6)
    # a point 1 unit off the line along its normal
    off = np.array([-np.sin(t), np.cos(t)])
    assert tilted.distance(pts[0] + off)[0] == pytest.approx(1.0)


def test_fit_line_needs_two_distinct_points():
    with pytest.raises(ValueError, match="at least two"):
        fit_line([[1.0, 2.0]])
    with pytest.raises(ValueError, match="coincide"):
        fit_line([[1.0, 2.0], [1.0, 2.0]])


def test_edge_diameter_of_parallel_tilted_edges():
    t = np.radians(12.0)
    d = np.array([np.cos(t), np.sin(t)])
    n = np.array([-np.sin(t), np.cos(t)])
    lateral = np.array([s * d for s in (0.0, 20.0)])
    medial = np.array([s * d + 40.0 * n for s in (3.0, 25.0)])
    diameter, angle = edge_diameter(lateral, medial)
    assert diameter == pytest.approx(40.0)
    assert angle == pytest.approx(0.0, abs=1e-9)


def test_magnification_formula_eq1():
    assert magnification_pct(36.6, 36.6) == pytest.approx(0.0)
    assert magnification_pct(40.26, 36.6) == pytest.approx(10.0)
    with pytest.raises(ValueError):
        magnification_pct(1.0, 0.0)


def test_pixels_to_mm_uses_column_then_row_spacing():
    mm = pixels_to_mm([[10.0, 20.0]], (0.2, 0.1))  # (row, column) spacing
    assert mm[0] == pytest.approx([1.0, 4.0])


def _radiograph(path, **kwargs):
    return write_radiograph(
        path, np.zeros((512, 512)), patient_id="P1", sex="F", age_years=70, study_date=dt.date(2015, 3, 1),
        **film_spacing(**kwargs)
    )


def test_read_radiograph_pixel_spacing(tmp_path):
    rg = read_radiograph(_radiograph(tmp_path / "a.dcm"), **spacing_kw())
    assert rg.spacing_mm == (0.136, 0.136)
    assert rg.spacing_source == "PixelSpacing"
    assert (rg.patient_id, rg.sex, rg.age_years) == ("P1", "F", 70)


def test_imager_pixel_spacing_only_is_converted_by_the_documented_rule(tmp_path):
    path = _radiograph(tmp_path / "b.dcm", pixel_spacing_mm=None)
    rg = read_radiograph(path, **spacing_kw(device_correction=1.0515))
    assert rg.spacing_mm[0] == pytest.approx(0.143 / 1.0515)
    assert "ImagerPixelSpacing" in rg.spacing_source
    # an EstimatedRadiographicMagnificationFactor in the file takes precedence
    ds = pydicom.dcmread(path)
    ds.EstimatedRadiographicMagnificationFactor = 1.1
    ds.save_as(path)
    assert read_radiograph(path, **spacing_kw()).spacing_mm[0] == pytest.approx(0.143 / 1.1)
    with pytest.raises(MissingTagError, match="PixelSpacing"):
        read_radiograph(path, **spacing_kw(fallback=False))


def test_missing_spacing_names_file_and_tags(tmp_path):
    path = _radiograph(tmp_path / "c.dcm", pixel_spacing_mm=None, imager_pixel_spacing_mm=None)
    with pytest.raises(MissingTagError) as err:
        read_radiograph(path, **spacing_kw())
    assert "c.dcm" in str(err.value)
    assert err.value.tags == ("PixelSpacing", "ImagerPixelSpacing")


def test_not_a_dicom_file(tmp_path):
    bad = tmp_path / "d.dcm"
    bad.write_text("hello")
    with pytest.raises(InputDataError, match="d.dcm"):
        read_radiograph(bad, **spacing_kw())


def test_annotation_roundtrip_and_bad_annotations(tmp_path):
    path = write_edge_annotation(tmp_path / "R1" / "main.csv", [[10, 5], [11, 60]], [[50, 6], [51, 61]])
    ann = read_edge_annotation(path, MIN_EDGE_POINTS)
    assert (ann.image_id, ann.observer) == ("R1", "main")
    assert ann.lateral_px.shape == (2, 2) and ann.medial_px.shape == (2, 2)

    one_edge = tmp_path / "R2" / "main.csv"
    one_edge.parent.mkdir()
    pd.DataFrame({" ": [1, 2], "X": [1, 2], "Y": [3, 4], "Counter": [0, 0]}).to_csv(one_edge, index=False)
    with pytest.raises(InputDataError, match=r"R2.*no point on the medial edge"):
        read_edge_annotation(one_edge, MIN_EDGE_POINTS)

    few = tmp_path / "R3" / "main.csv"
    few.parent.mkdir()
    pd.DataFrame({" ": [1, 2, 3], "X": [1, 2, 3], "Y": [3, 4, 5], "Counter": [0, 0, 1]}).to_csv(few, index=False)
    with pytest.raises(InputDataError, match=r"1 point\(s\) on the medial edge, at least 2"):
        read_edge_annotation(few, MIN_EDGE_POINTS)

    text = tmp_path / "R4" / "main.csv"
    text.parent.mkdir()
    text.write_text(" ,X,Y,Counter\n1,a,3,0\n")
    with pytest.raises(InputDataError, match="non-numeric coordinate or counter"):
        read_edge_annotation(text, MIN_EDGE_POINTS)


def _study(tmp_path, rows, annotations):
    (tmp_path / "dicom").mkdir()
    sheet_rows = []
    for image_id, height in rows:
        _radiograph(tmp_path / "dicom" / f"{image_id}.dcm")
        sheet_rows.append({"image_id": image_id, "patient_id": f"P{image_id}", "sex": "F", "age": 70,
                           "height_cm": height, "weight_kg": 70, "file": f"dicom/{image_id}.dcm"})
    sheet = tmp_path / "radiographs.tsv"
    pd.DataFrame(sheet_rows).to_csv(sheet, sep="\t", index=False)
    for image_id, observer, lat, med in annotations:
        write_edge_annotation(tmp_path / "annotations" / image_id / f"{observer}.csv", lat, med)
    return sheet


def test_study_with_bad_inputs_records_exclusions(tmp_path):
    width_px = 1.1 * 36.6 / 0.136  # 10 % magnification
    good = ([[100, 10], [100, 300]], [[100 + width_px, 12], [100 + width_px, 290]])
    sheet = _study(
        tmp_path,
        [("A", 170), ("B", "")],
        [("A", "main", *good), ("B", "main", *good), ("Z", "main", *good)],
    )
    sheet_df, per_image, excl = measure_study(sheet, tmp_path, tmp_path / "annotations", **measure_study_kw())
    cohort, excl = cohort_table(sheet_df, per_image, excl, project_config()["magnification"]["main_observer"],
                                **readings_kw())
    assert list(cohort["image_id"]) == ["A"]
    assert cohort["magnification_pct"].iloc[0] == pytest.approx(10.0, abs=0.05)
    reasons = dict(zip(excl["image_id"], excl["reason"]))
    assert "height not documented" in reasons["B"]
    assert "not in the sheet" in reasons["Z"]


def test_non_numeric_height_is_an_error_naming_the_file(tmp_path):
    sheet = _study(tmp_path, [("A", "tall")], [])
    with pytest.raises(InputDataError, match=r"radiographs.tsv: image_id A: column height_cm is not a number"):
        read_radiograph_sheet(sheet)
