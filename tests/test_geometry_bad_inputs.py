"""Bad input of the geometry stage: CT series, STL, segmentation CSVs, implant edges."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pydicom
import pytest
import trimesh

from conftest import load_config
from rtsa.errors import InputDataError
from rtsa.geometry.mesh import ct_to_mesh
from rtsa.geometry.segmentation import read_segmentation
from rtsa.io.ct import read_ct_series, read_stl, write_ct_series

MIN_CONTOUR_POINTS = load_config()["geometry"]["min_contour_points"]


def ball_volume(n=24, spacing=1.0):
    z, y, x = np.mgrid[0:n, 0:n, 0:n] * spacing
    c = (n - 1) * spacing / 2
    r = np.sqrt((x - c) ** 2 + (y - c) ** 2 + (z - c) ** 2)
    return 800.0 / (1 + np.exp((r - 0.35 * n * spacing) / 0.4))


def write(tmp_path, vol, slice_mm=1.5):
    return write_ct_series(tmp_path / "ct", vol, origin=(-10.0, -20.0, -300.0), pixel_mm=0.8, slice_mm=slice_mm,
                           patient_id="P1", sex="F", age_years=70, uid_seed="t")


def test_ct_roundtrip_and_mesh(tmp_path):
    vol = ball_volume()
    folder = write(tmp_path, vol)
    ct = read_ct_series(folder)
    assert ct.hu.shape == vol.shape
    assert np.abs(ct.hu - vol).max() <= 0.5  # stored as integers + 1024
    assert ct.slice_mm == pytest.approx(1.5) and ct.pixel_mm == (0.8, 0.8)
    assert np.allclose(ct.affine[:3, 3], [-10.0, -20.0, -300.0])
    mesh = ct_to_mesh(ct, 400.0, n_nodes=500)
    assert mesh.is_watertight and len(mesh.vertices) <= 500
    # an ellipsoid with semi-axes 8.4 * (0.8, 0.8, 1.5) mm
    ext = mesh.bounds[1] - mesh.bounds[0]
    assert ext == pytest.approx(2 * 8.4 * np.array([0.8, 0.8, 1.5]), rel=0.08)


def test_ct_missing_slice(tmp_path):
    folder = write(tmp_path, ball_volume())
    (folder / "slice_010.dcm").unlink()
    with pytest.raises(InputDataError, match="missing slice") as err:
        read_ct_series(folder)
    assert str(folder) in str(err.value)


def test_ct_inconsistent_spacing(tmp_path):
    folder = write(tmp_path, ball_volume())
    f = folder / "slice_012.dcm"
    ds = pydicom.dcmread(f)
    pos = [float(v) for v in ds.ImagePositionPatient]
    ds.ImagePositionPatient = [pos[0], pos[1], pos[2] + 0.6]
    ds.save_as(f)
    with pytest.raises(InputDataError, match="inconsistent slice spacing|missing slice"):
        read_ct_series(folder)


def test_ct_pixel_spacing_differs(tmp_path):
    folder = write(tmp_path, ball_volume())
    f = folder / "slice_005.dcm"
    ds = pydicom.dcmread(f)
    ds.PixelSpacing = [0.9, 0.9]
    ds.save_as(f)
    with pytest.raises(InputDataError, match="PixelSpacing differs"):
        read_ct_series(folder)


def test_stl_empty_and_non_manifold(tmp_path):
    empty = tmp_path / "empty.stl"
    empty.write_text("solid empty\nendsolid empty\n")
    with pytest.raises(InputDataError, match="empty|not a readable"):
        read_stl(empty)
    box = trimesh.creation.box((10, 10, 10))
    good = tmp_path / "box.stl"
    box.export(good)
    assert read_stl(good).is_watertight
    open_box = trimesh.Trimesh(box.vertices, box.faces[:-2])
    bad = tmp_path / "open.stl"
    open_box.export(bad)
    with pytest.raises(InputDataError, match="not closed and manifold") as err:
        read_stl(bad)
    assert "open.stl" in str(err.value)


def _csv(path, groups):
    rows = [(x, y, k) for k, pts in groups for x, y in pts]
    pd.DataFrame(rows, columns=["X", "Y", "Counter"]).to_csv(path)
    return path


def _circle(n, r=50.0, c=(200.0, 300.0)):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.c_[c[0] + r * np.cos(t), c[1] + r * np.sin(t)]


def test_segmentation_checks(tmp_path):
    ok = _csv(tmp_path / "ok.csv", [(0, _circle(30)), (1, _circle(20, 30, (100, 100)))])
    seg = read_segmentation(ok, min_contour_points=MIN_CONTOUR_POINTS)
    assert seg.mm(0, (0.2, 0.1))[:, 0].max() == pytest.approx(25.0)  # X * column spacing
    assert seg.mm(0, (0.2, 0.1))[:, 1].max() == pytest.approx(-0.2 * 250.0, abs=0.1)  # -Y * row spacing
    short = _csv(tmp_path / "short.csv", [(0, _circle(5)), (1, _circle(20))])
    with pytest.raises(InputDataError, match="humerus contour has 5 points") as err:
        read_segmentation(short, min_contour_points=MIN_CONTOUR_POINTS)
    assert "short.csv" in str(err.value)
    c = _circle(30)
    c[[3, 17]] = c[[17, 3]]  # two swapped clicks make the outline cross itself
    crossing = _csv(tmp_path / "cross.csv", [(0, c), (1, _circle(20))])
    with pytest.raises(InputDataError, match="self-intersecting"):
        read_segmentation(crossing, min_contour_points=MIN_CONTOUR_POINTS)
    missing = _csv(tmp_path / "nocl.csv", [(0, _circle(30))])
    with pytest.raises(InputDataError, match="Counter 1"):
        read_segmentation(missing, min_contour_points=MIN_CONTOUR_POINTS)
    with pytest.raises(InputDataError, match="Counter 2"):
        read_segmentation(ok, required=(0, 1, 2, 3, 4, 5), min_contour_points=MIN_CONTOUR_POINTS)
