"""The parallax correction between the clavicle plane and the joint plane (rtsa.geometry.parallax,
docs/geometry.md "Parallax correction"): exact on a synthetic point-source film, the config
switch of the geometry pipeline, the missing-tag message."""

from __future__ import annotations

import datetime as dt
from types import SimpleNamespace

import numpy as np
import pydicom
import pytest
from conftest import project_config

from rtsa.demo import films
from rtsa.errors import InputDataError
from rtsa.geometry import parallax, pipeline
from rtsa.geometry.shoulder import RadiographInput
from rtsa.io.dicom import distance_source_to_detector, write_radiograph

ROWS, COLUMNS, SPACING = 512, 480, 0.272


def _film(sid: float, mag: float, offset) -> films.Film:
    """A point-source demo film: SOD = SID / (1 + M/100), the joint at ``offset`` from the central ray."""
    return films.Film(side="R", mag=mag, gamma_deg=3.0, t_mm=np.zeros(2), spacing=SPACING, projection="point_source",
                      rows=ROWS, columns=COLUMNS, sid=sid, sod=sid / (1 + mag / 100.0), offset=np.asarray(offset, float))


def _dicom(path, sid: float | None):
    write_radiograph(path, np.zeros((ROWS, COLUMNS), np.uint16), patient_id="P1", sex="F", age_years=70,
                     study_date=dt.date(2016, 1, 1), pixel_spacing_mm=SPACING, imager_pixel_spacing_mm=0.286,
                     laterality="R", uid_seed=str(path))
    if sid is not None:
        ds = pydicom.dcmread(path)
        ds.DistanceSourceToDetector = sid
        ds.save_as(path, enforce_file_format=True)
    return path


def _px_to_mm(px):
    """The segmentation's pixel -> image-mm convention (rtsa.geometry.segmentation: x = col s, y = -row s)."""
    return np.column_stack([px[:, 0] * SPACING, -px[:, 1] * SPACING])


@pytest.mark.parametrize("sid, mag, offset, depth", [(1000.0, 12.0, [-60.0, 40.0], 30.0),
                                                     (1150.0, 9.0, [25.0, -70.0], 22.0)])
def test_clavicle_points_are_mapped_exactly_to_the_joint_plane(tmp_path, sid, mag, offset, depth):
    """Points at a known depth, projected by a point source, land where the same points at the
    joint's depth project - through the DICOM's SID and Rows/Columns, the fitted M and the depth."""
    film = _film(sid, mag, offset)
    rng = np.random.default_rng(4)
    lat_sup = np.column_stack([rng.uniform(-90.0, 10.0, 25), rng.uniform(-5.0, 35.0, 25)])
    clav3d = np.column_stack([lat_sup[:, 0], np.full(25, depth), lat_sup[:, 1]])
    traced = _px_to_mm(film.px(clav3d))  # what the operator's clicks give in image mm
    at_joint = _px_to_mm(film.px(lat_sup))  # the same points at the joint's depth
    assert np.abs(traced - at_joint).max() > 1.0  # the parallax is there to correct
    geom = parallax.film_geometry(_dicom(tmp_path / "f.dcm", sid), (SPACING, SPACING))
    assert geom.sid_mm == pytest.approx(sid)
    rad = RadiographInput(humerus=at_joint.copy(), clavicle=traced)
    out, rec = parallax.correct_clavicle(rad, geom, mag, depth)
    assert np.allclose(out.clavicle, at_joint, atol=1e-9)
    assert np.array_equal(out.humerus, rad.humerus)  # the joint-plane contours are left alone
    assert rec["sod_mm"] == pytest.approx(film.sod) and rec["factor"] == pytest.approx((film.sod - depth) / film.sod)
    # a wrong depth leaves a residual of the same sign, proportional to the depth error
    wrong, _ = parallax.correct_clavicle(rad, geom, mag, depth - 10.0)
    assert 0.0 < np.abs(wrong.clavicle - at_joint).max() < np.abs(traced - at_joint).max()


def test_factor_checks():
    assert parallax.source_joint_distance(1100.0, 10.0) == pytest.approx(1000.0)
    assert parallax.joint_plane_factor(1000.0, 0.0) == 1.0
    with pytest.raises(ValueError, match="smaller than the source-joint distance"):
        parallax.joint_plane_factor(30.0, 40.0)
    assert parallax.check_config({"correct": False, "clavicle_depth_mm": 30.0}) is None
    assert parallax.check_config(None) is None
    assert parallax.check_config({"correct": True, "clavicle_depth_mm": 25}) == {"correct": True, "clavicle_depth_mm": 25.0}
    with pytest.raises(ValueError, match="clavicle_depth_mm"):
        parallax.check_config({"correct": True, "clavicle_depth_mm": -1.0})


def test_missing_sid_names_the_file_and_the_tag(tmp_path):
    path = _dicom(tmp_path / "nosid.dcm", None)
    assert distance_source_to_detector(path) is None
    with pytest.raises(InputDataError) as err:
        parallax.film_geometry(path, (SPACING, SPACING))
    msg = str(err.value)
    assert "nosid.dcm" in msg and "DistanceSourceToDetector (0018,1110)" in msg and "geometry.parallax.correct" in msg
    bad = _dicom(tmp_path / "bad.dcm", 1000.0)
    ds = pydicom.dcmread(bad)
    ds.DistanceSourceToDetector = "-5"
    ds.save_as(bad, enforce_file_format=True)
    with pytest.raises(InputDataError, match="bad.dcm.*positive"):
        distance_source_to_detector(bad)


def _fake_result(m_pre, m_post, cor_medial):
    return {"results": {"cor_medial_mm": cor_medial}, "converged": True, "not_converged": [],
            "preop_fit": {"magnification_pct": m_pre}, "postop_fit": {"magnification_pct": m_post},
            "clavicle_fit": {"mutual_magnification": 1.0}, "settings": {"search": "pruned"}}


@pytest.fixture()
def fake_shoulder(tmp_path, monkeypatch):
    """A sheet row whose two films carry SIDs, with the CT, the segmentations and the method
    replaced by stand-ins that record what they were given."""
    row = {"shoulder_id": "S1", "patient_id": "P1", "side": "R", "glenosphere": "concentric", "ct": "ct",
           "preop_radiograph": "pre.dcm", "postop_radiograph": "post.dcm",
           "preop_segmentation": "pre.csv", "postop_segmentation": "post.csv"}
    _dicom(tmp_path / "pre.dcm", 1000.0)
    _dicom(tmp_path / "post.dcm", 1100.0)
    clav = np.array([[10.0, -20.0], [60.0, -30.0], [70.0, -60.0]])
    calls = []

    def load_radiograph(dicom_path, seg_path, *, postop, **kw):
        return RadiographInput(humerus=np.zeros((3, 2)), clavicle=clav.copy(), spacing_mm=(SPACING, SPACING),
                               path=str(seg_path))

    def measure(mesh, pre, post, *, side, glenosphere, settings, model=None):
        calls.append((pre.clavicle.copy(), post.clavicle.copy()))
        return _fake_result(12.0, 14.0, float(len(calls)))

    monkeypatch.setattr(pipeline, "load_humerus", lambda *a, **k: None)
    monkeypatch.setattr(pipeline, "load_radiograph", load_radiograph)
    # run_shoulder and the parallax correction import the method when they run: replaced where it lives
    monkeypatch.setattr("rtsa.geometry.shoulder.measure_shoulder", measure)
    settings = SimpleNamespace(virtual_surgery=False, min_contour_points=8, segmentation_unit="px",
                               mesh_nodes=None, stl_orientation="rotate", surface_level="threshold")
    return SimpleNamespace(row=row, root=tmp_path, clav=clav, calls=calls, settings=settings)


def test_config_switch(fake_shoulder, tmp_path):
    f = fake_shoulder
    kw = {"threshold_hu": 400.0, "radiograph_kw": {}}
    depth = project_config()["geometry"]["parallax"]["clavicle_depth_mm"]
    for off in (None, {"correct": False, "clavicle_depth_mm": depth}):  # the thesis's method: one pass, as traced
        f.calls.clear()
        res, _ = pipeline.run_shoulder(f.row, f.root, f.settings, parallax=off, **kw)
        assert len(f.calls) == 1 and "parallax" not in res and "parallax" not in res["settings"]
        assert np.array_equal(f.calls[0][0], f.clav)
    f.calls.clear()
    res, _ = pipeline.run_shoulder(f.row, f.root, f.settings, parallax={"correct": True, "clavicle_depth_mm": depth}, **kw)
    assert len(f.calls) == 2  # the first pass, then one refit on the corrected contours
    assert res["results"]["cor_medial_mm"] == 2.0 and res["parallax"]["first_pass"]["results"]["cor_medial_mm"] == 1.0
    centre = np.array([COLUMNS / 2 * SPACING, -ROWS / 2 * SPACING])
    for (name, sid, m), got in zip((("preop", 1000.0, 12.0), ("postop", 1100.0, 14.0)), f.calls[1]):
        sod = sid / (1 + m / 100.0)
        assert np.allclose(got, centre + (sod - depth) / sod * (f.clav - centre))
        assert res["parallax"][name]["file"].endswith({"preop": "pre.dcm", "postop": "post.dcm"}[name])
        assert res["parallax"][name]["factor_residual"] == pytest.approx(0.0)  # the stand-in refits to the same M
    assert res["settings"]["parallax"] == {"correct": True, "clavicle_depth_mm": depth}  # tells it from uncorrected
    # the config block is in config.yaml and off by default (the thesis's method)
    assert project_config()["geometry"]["parallax"]["correct"] is False


def test_switch_on_without_the_tag_stops_with_the_file(fake_shoulder):
    f = fake_shoulder
    _dicom(f.root / "post.dcm", None)
    with pytest.raises(InputDataError, match="post.dcm.*DistanceSourceToDetector"):
        pipeline.run_shoulder(f.row, f.root, f.settings, parallax={"correct": True, "clavicle_depth_mm": 30.0},
                              threshold_hu=400.0, radiograph_kw={})
