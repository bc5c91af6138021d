"""The robust articular sphere and the resected postoperative model: a humerus whose
greater tuberosity reaches within 2 mm of the head's apex, built here with a known sphere."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from skimage.measure import marching_cubes

from conftest import geometry_settings, load_config
from conftest import sphere_method as config_sphere_method
from rtsa.geometry.mesh import decimate
from rtsa.geometry.shoulder import resection, sphere_method
from rtsa.geometry.sphere import articular_fit, humerus_axis

BAND = config_sphere_method(method="band")  # every node of the head band (thesis)
DISTAL_BAND_MM = tuple(load_config()["geometry"]["distal_band_mm"])

R = 23.0  # true head radius [mm], centre at the origin
CUT = 0.25  # the head cap ends 0.25 R below the centre along the neck axis (articular margin)


def _ellipsoid(p, c, r):
    return (np.linalg.norm((p - c) / r, axis=-1) - 1.0) * r.min()


def bone(tuberosity_gap_mm: float | None = 1.5, voxel: float = 0.7, nodes: int = 10_000):
    """Head sphere cap (radius R, centre 0, neck axis at 135 deg neck-shaft angle, medial = -x),
    a metaphysis, optionally a greater tuberosity whose top lies ``tuberosity_gap_mm`` below the
    apex (z = R), and a shaft down to z = -110; marching cubes of the union, decimated."""
    a = np.radians(45.0)
    n = np.array([-np.sin(a), 0.0, np.cos(a)])
    m = -0.5 * R * n + np.array([0.0, 0.0, -0.35 * R])

    def sdf(p):
        head = np.maximum(np.linalg.norm(p, axis=-1) - R, -(p @ n) - CUT * R)
        d = np.minimum(head, _ellipsoid(p, m, np.array([0.7, 0.65, 1.2]) * R))
        if tuberosity_gap_mm is not None:
            rt = np.array([0.35, 0.4, 0.4]) * R
            d = np.minimum(d, _ellipsoid(p, np.array([0.8 * R, 0.0, R - tuberosity_gap_mm - rt[2]]), rt))
        shaft = np.maximum(np.hypot(p[..., 0] - m[0], p[..., 1]) - 11.0,
                           np.maximum(p[..., 2] - m[2], -110.0 - p[..., 2]))
        return np.minimum(d, shaft)

    lo, hi = np.array([-35.0, -35.0, -115.0]), np.array([45.0, 35.0, R + 5.0])
    grid = np.stack(np.meshgrid(*[np.arange(a_, b_, voxel) for a_, b_ in zip(lo, hi)], indexing="ij"), -1)
    v, f, _, _ = marching_cubes(sdf(grid), 0.0, spacing=(voxel,) * 3)
    mesh = trimesh.Trimesh(v + lo, f[:, ::-1], process=True)
    if mesh.volume < 0:
        mesh.invert()
    return decimate(mesh, nodes), n


@pytest.fixture(scope="module")
def tuberosity_bone():
    return bone(1.5)


def _trimmed():
    return sphere_method(geometry_settings())


def test_config_default_is_the_trimmed_method():
    assert _trimmed().method == "trimmed"


def test_band_fit_is_biased_by_a_high_tuberosity(tuberosity_bone):
    mesh, _ = tuberosity_bone
    v = np.asarray(mesh.vertices)
    assert v[:, 2].max() == pytest.approx(R, abs=0.3)  # the apex is the head's
    band, _ = articular_fit(v, 25.0, BAND)
    assert np.linalg.norm(band.centre) > 1.0 or abs(band.radius - R) > 0.5


def test_trimmed_fit_recovers_the_sphere(tuberosity_bone):
    mesh, _ = tuberosity_bone
    v = np.asarray(mesh.vertices)
    s, mask = articular_fit(v, 25.0, _trimmed(), normals=mesh.vertex_normals)
    assert np.linalg.norm(s.centre) < 0.3 and abs(s.radius - R) < 0.3
    # the inliers are the head's: none on the tuberosity (outside the sphere by > 1 mm)
    assert (np.abs(np.linalg.norm(v[mask], axis=1) - R) < 0.5).all()
    # the axis runs from the robust centre
    ax = humerus_axis(v, 25.0, DISTAL_BAND_MM, method=_trimmed(), normals=mesh.vertex_normals)
    assert np.allclose(ax.sphere.centre, s.centre) and ax.articular.sum() == mask.sum()


@pytest.mark.parametrize("band_mm", [10.0, 40.0])
def test_trimmed_fit_holds_over_the_band(tuberosity_bone, band_mm):
    mesh, _ = tuberosity_bone
    s, _ = articular_fit(mesh.vertices, band_mm, _trimmed(), normals=mesh.vertex_normals)
    assert np.linalg.norm(s.centre) < 0.3 and abs(s.radius - R) < 0.3


def test_trimmed_agrees_with_band_on_a_plain_head():
    """Without non-articular bone in the band (a 10 mm band of a bone without tuberosity) the
    trimmed fit is the band fit."""
    mesh, _ = bone(None)
    band, _ = articular_fit(mesh.vertices, 10.0, BAND)
    trim, _ = articular_fit(mesh.vertices, 10.0, _trimmed(), normals=mesh.vertex_normals)
    assert np.linalg.norm(band.centre - trim.centre) < 0.05 and abs(band.radius - trim.radius) < 0.05


def test_trimmed_fit_on_the_demo_humerus():
    """The demo's parametric humerus (rtsa.demo.analytic_anatomy): the trimmed fit finds its sphere and
    is never worse than the band fit (whose band reaches the metaphysis)."""
    from conftest import project_config
    from rtsa.demo.analytic_anatomy import make_humerus

    hum = make_humerus(np.random.default_rng(3), project_config()["demo"]["geometry"])
    lo, hi, step = np.array([-45.0, -45.0, hum.z_crop - 2.0]), np.array([45.0, 45.0, hum.head_radius + 3.0]), 0.8
    grid = np.stack(np.meshgrid(*[np.arange(a, b, step) for a, b in zip(lo, hi)], indexing="ij"), -1)
    v, f, _, _ = marching_cubes(hum.sdf(grid.reshape(-1, 3)).reshape(grid.shape[:3]), 0.0, spacing=(step,) * 3)
    mesh = decimate(trimesh.Trimesh(v + lo, f[:, ::-1], process=True), 10_000)
    band, _ = articular_fit(mesh.vertices, 25.0, BAND)
    trim, _ = articular_fit(mesh.vertices, 25.0, _trimmed(), normals=mesh.vertex_normals)
    err_t = np.linalg.norm(trim.centre - hum.head_centre)
    assert err_t < 0.3 and abs(trim.radius - hum.head_radius) < 0.3
    assert err_t <= np.linalg.norm(band.centre - hum.head_centre) + 0.05
    assert np.linalg.norm(band.centre - trim.centre) < 2.0  # the band fit is off by its metaphysis only


def test_trimmed_fit_needs_an_articular_surface():
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError):
        articular_fit(rng.normal(size=(8, 3)), 100.0, _trimmed())


@pytest.mark.parametrize("rule", ["margin", "articular"])
def test_resection_removes_the_whole_head_and_keeps_the_shaft(tuberosity_bone, rule):
    mesh, n = tuberosity_bone
    v = np.asarray(mesh.vertices)
    s = geometry_settings(resection_rule=rule)
    ax = humerus_axis(v, s.head_band_mm, tuple(s.distal_band_mm), method=sphere_method(s), normals=mesh.vertex_normals)
    res = resection(v, ax, s, normals=mesh.vertex_normals, edges=mesh.edges_unique)
    dist = np.linalg.norm(v, axis=1)
    cap = (np.abs(dist - R) < 0.2) & (v @ n > -CUT * R + 1.0)  # the articular cap, 1 mm above its margin
    assert cap.sum() > 500
    assert not (res.keep & cap).any()
    shaft = v[:, 2] < -40.0
    assert res.keep[shaft].all()
    if rule == "margin":
        assert res.neck_axis @ n > np.cos(np.radians(15.0))
        # the plane lies at the articular margin, within the margin rule's slack
        assert -CUT * R - 4.0 < res.plane_mm < -CUT * R + 1.0


def test_resection_offset_moves_the_plane(tuberosity_bone):
    mesh, _ = tuberosity_bone
    v = np.asarray(mesh.vertices)
    s0 = geometry_settings(resection_rule="margin", resection_offset_mm=0.0)
    s3 = geometry_settings(resection_rule="margin", resection_offset_mm=3.0)
    ax = humerus_axis(v, 25.0, DISTAL_BAND_MM, method=sphere_method(s0), normals=mesh.vertex_normals)
    r0 = resection(v, ax, s0, normals=mesh.vertex_normals, edges=mesh.edges_unique)
    r3 = resection(v, ax, s3, normals=mesh.vertex_normals, edges=mesh.edges_unique)
    assert r3.plane_mm == pytest.approx(r0.plane_mm - 3.0)
    assert r3.keep.sum() < r0.keep.sum() and not (r3.keep & ~r0.keep).any()


def test_resection_sensitivity_varies_the_articular_tolerance(tuberosity_bone):
    from rtsa.verification.sensitivity import default_value, overrides, settings_for

    assert overrides("resection", 2.0) == {"articular_tolerance_mm": 2.0}
    with pytest.raises(ValueError):
        overrides("resection", -1.0)
    base = geometry_settings(resection_rule="articular")  # the rule whose tolerance the analysis varies
    assert default_value("resection", base) == base.articular_tolerance_mm
    mesh, _ = tuberosity_bone
    v = np.asarray(mesh.vertices)
    ax = humerus_axis(v, 25.0, DISTAL_BAND_MM, method=sphere_method(base), normals=mesh.vertex_normals)
    kept = [resection(v, ax, settings_for("resection", t, base)).keep.sum() for t in (0.5, 1.5, 4.0)]
    assert kept[0] > kept[1] > kept[2]  # a larger tolerance takes more of the bone around the head
