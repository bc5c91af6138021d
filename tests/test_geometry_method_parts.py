"""Unit tests of the geometry method's parts: sphere fit, axis, projection and hull, overlap
optimiser, line intersection, implant COR (thesis 4.2.4-4.2.8)."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from conftest import load_config, sphere_method
from rtsa.errors import InputDataError
from rtsa.geometry.fitting import fit_clavicle, magnification_values, scan_humerus
from rtsa.geometry.implant import intersect, midline, offset_inferior
from rtsa.geometry.overlap import Moving, Target, check_contour, polygon_moments
from rtsa.geometry.projection import project, view_angles, view_hulls
from rtsa.geometry.sphere import fit_sphere, humerus_axis
from rtsa.lines import Line

G = load_config()["geometry"]
BAND = sphere_method(method="band")  # every node of the head band (thesis)


def sphere_points(centre, r, n, rng, cap_deg=180.0):
    v = rng.normal(size=(n, 3))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    keep = np.degrees(np.arccos(v[:, 2])) <= cap_deg
    return np.asarray(centre) + r * v[keep]


def test_sphere_fit_exact():
    rng = np.random.default_rng(0)
    p = sphere_points([3.0, -2.0, 7.0], 23.5, 200, rng)
    s = fit_sphere(p)
    assert np.allclose(s.centre, [3.0, -2.0, 7.0], atol=1e-9)
    assert s.radius == pytest.approx(23.5, abs=1e-9)
    assert s.rms_residual < 1e-9


def test_sphere_fit_noisy_cap():
    rng = np.random.default_rng(1)
    p = sphere_points([0.0, 0.0, 0.0], 24.0, 6000, rng, cap_deg=60.0)
    p += rng.normal(0.0, 0.2, p.shape)
    s = fit_sphere(p)
    assert np.linalg.norm(s.centre) < 0.5
    assert s.radius == pytest.approx(24.0, abs=0.5)
    with pytest.raises(ValueError):
        fit_sphere(np.c_[rng.normal(size=(20, 2)), np.zeros(20)])  # coplanar


def synthetic_humerus(rng, tilt=(0.05, -0.03)):
    """Head sphere (centre 0) + a shaft cylinder down to z = -120 along a tilted axis."""
    head = sphere_points([0, 0, 0], 22.0, 5000, rng, cap_deg=110.0)
    axis = np.array([tilt[0], tilt[1], -1.0])
    axis /= np.linalg.norm(axis)
    t = rng.uniform(30.0, 120.0 / abs(axis[2]), 8000)
    e1 = np.cross(axis, [1.0, 0, 0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis, e1)
    a = rng.uniform(0, 2 * np.pi, len(t))
    shaft = t[:, None] * axis + 10.0 * (np.cos(a)[:, None] * e1 + np.sin(a)[:, None] * e2)
    shaft = shaft[shaft[:, 2] >= -120.0]
    return np.vstack([head, shaft]), axis


def test_axis_from_head_centre_to_distal_band():
    rng = np.random.default_rng(2)
    pts, axis = synthetic_humerus(rng)
    ax = humerus_axis(pts, 15.0, G["distal_band_mm"], method=BAND)
    assert np.linalg.norm(ax.sphere.centre) < 0.3
    # the distal band is symmetric about the shaft axis: the axis is the shaft's
    assert np.degrees(np.arccos(ax.direction @ axis)) < 0.5


def test_projection_and_hull():
    rng = np.random.default_rng(3)
    pts, _ = synthetic_humerus(rng)
    ax = humerus_axis(pts, 15.0, G["distal_band_mm"], method=BAND)
    assert len(view_angles(5.0)) == 72 and len(view_angles(20.0)) == 18
    with pytest.raises(ValueError):
        view_angles(7.0)
    views = view_hulls(pts, ax, 30.0)
    assert len(views) == 12
    for v in views:
        proj = project(pts, ax, v.angle_deg)
        hull = shapely.Polygon(v.hull)
        assert hull.is_valid and hull.exterior.is_ccw
        # the hull holds every projected point and touches the extremes
        assert shapely.contains(hull.buffer(1e-6), shapely.points(proj)).all()
        assert hull.bounds[3] == pytest.approx(proj[:, 1].max())
        # head centre at the origin, axis along +y
        assert hull.contains(shapely.Point(0.0, 0.0))
    # a view and the opposite view are mirror images about the axis
    a, b = shapely.Polygon(views[0].hull), shapely.Polygon(views[6].hull)
    mirrored = shapely.Polygon(np.asarray(b.exterior.coords) * [-1.0, 1.0])
    assert a.symmetric_difference(mirrored).area < 1e-6 * a.area


def test_polygon_moments_rectangle():
    rect = np.array([[0, 0], [10, 0], [10, 2], [0, 2]], float)
    area, c, ang = polygon_moments(rect)
    assert area == pytest.approx(20.0) and np.allclose(c, [5, 1])
    assert abs(ang) < 1e-9
    rot = rect @ np.array([[np.cos(0.5), np.sin(0.5)], [-np.sin(0.5), np.cos(0.5)]])
    assert polygon_moments(rot)[2] == pytest.approx(np.degrees(0.5))


def _shape():
    t = np.linspace(0, 2 * np.pi, 60, endpoint=False)
    return np.c_[12 * np.cos(t) + 3 * np.cos(3 * t), 35 * np.sin(t) + 4 * np.sin(2 * t)]


def test_overlap_recovers_known_shift_rotation_and_scale():
    target = _shape()
    ang = np.radians(23.0)
    r = np.array([[np.cos(ang), -np.sin(ang)], [np.sin(ang), np.cos(ang)]])
    moving = 1.12 * (target @ r.T) + [40.0, -15.0]  # radiograph: magnified, rotated, shifted
    scales = 1 / (1 + magnification_values(6.0, 18.0, 1.0) / 100)
    mv, tg = Moving(moving), Target(target)
    fits = [mv.fit(tg, s, [mv.aligned_start(tg)]) for s in scales]
    best = int(np.argmax([f.iou for f in fits]))
    assert 1 / scales[best] == pytest.approx(1.12, abs=1e-9)
    f = fits[best]
    assert f.iou > 0.999 and f.converged
    assert np.allclose(f.pose.apply(moving), target, atol=0.05)
    assert ((f.pose.alpha_deg + 180) % 360 - 180) == pytest.approx(-23.0, abs=0.1)


def test_iou_cannot_be_won_by_enlarging():
    target = _shape()
    mv, tg = Moving(target), Target(target)
    x = np.r_[tg.centroid, 0.0]
    ious = [mv.iou(x, s, tg) for s in (0.8, 0.9, 1.0, 1.1, 1.25)]
    assert ious[2] == pytest.approx(1.0)
    assert ious[3] < 1 and ious[4] < ious[3] and ious[1] < 1 and ious[0] < ious[1]


def test_scan_pruned_equals_exhaustive_on_views():
    rng = np.random.default_rng(4)
    pts, _ = synthetic_humerus(rng)
    pts[:, 0] += 6.0 * (pts[:, 2] > 5) * (pts[:, 0] > 0)  # asymmetry: a "tuberosity"
    ax = humerus_axis(pts, 15.0, G["distal_band_mm"], method=BAND)
    views = view_hulls(pts, ax, 20.0)
    truth_view = 7
    ang = np.radians(170.0)
    r = np.array([[np.cos(ang), -np.sin(ang)], [np.sin(ang), np.cos(ang)]])
    contour = 1.1 * (views[truth_view].hull @ r.T) + [120.0, 80.0]
    mags = magnification_values(6.0, 14.0, 1.0)
    hulls = [v.hull for v in views]
    angles = [v.angle_deg for v in views]
    a = scan_humerus(contour, hulls, angles, mags, search="pruned", keep_views=3, min_iou=G["min_iou_humerus"])
    b = scan_humerus(contour, hulls, angles, mags, search="exhaustive", keep_views=G["keep_views"],
                     min_iou=G["min_iou_humerus"])
    assert a.view_index == b.view_index == truth_view
    assert a.magnification_pct == b.magnification_pct == pytest.approx(10.0)
    assert a.fit.iou == pytest.approx(b.fit.iou, abs=1e-4) and a.fit.iou > 0.999
    assert a.n_fits < b.n_fits


def test_clavicle_fit_finds_mutual_magnification():
    clav = np.c_[np.linspace(0, 90, 30), 8 * np.sin(np.linspace(0, 3, 30))]
    clav = np.vstack([clav + [0, 6], (clav - [0, 6])[::-1]])
    ang = np.radians(3.0)
    r = np.array([[np.cos(ang), -np.sin(ang)], [np.sin(ang), np.cos(ang)]])
    post = (clav @ r.T) / 1.04 + [5.0, -3.0]
    res = fit_clavicle(post, clav, magnification_values(0.9, 1.1, 0.01), min_iou=G["min_iou_clavicle"])
    assert res.ratio == pytest.approx(1.04, abs=1e-9)
    assert res.fit.iou > 0.995 and res.converged


def test_line_intersection_and_parallel_axes():
    a = Line(np.array([0.0, 0.0]), np.array([1.0, 0.0]))
    b = Line(np.array([3.0, -5.0]), np.array([0.0, 1.0]))
    assert np.allclose(intersect(a, b, min_angle_deg=G["min_axis_angle_deg"]), [3.0, 0.0])
    c = Line(np.array([0.0, 2.0]), np.array([np.cos(0.05), np.sin(0.05)]))
    with pytest.raises(InputDataError, match="parallel"):
        intersect(a, c, min_angle_deg=10.0, path="x.csv")


def test_implant_cor_from_edges_and_eccentric_offset():
    rng = np.random.default_rng(5)
    # humeral body: axis through (0, 0) along (0.1, -1); edges +-18.3 mm
    d = np.array([0.1, -1.0]) / np.linalg.norm([0.1, -1.0])
    n = np.array([-d[1], d[0]])
    t = np.linspace(10, 35, 5)
    ea, eb = t[:, None] * d + 18.3 * n, t[:, None] * d - 18.3 * n
    comp = midline(ea, eb[::-1])
    # anchor: horizontal through (0, 4), edges +- 4.5 mm
    u = np.linspace(-25, -10, 5)
    aa = np.c_[u, np.full(5, 4 + 4.5)]
    ab = np.c_[u, np.full(5, 4 - 4.5)] + rng.normal(0, 1e-3, (5, 2))
    anch = midline(aa, ab)
    cor = intersect(comp, offset_inferior(anch, 4.0), min_angle_deg=G["min_axis_angle_deg"])
    assert np.allclose(cor, [0.0, 0.0], atol=1e-2)


def test_contour_checks():
    with pytest.raises(InputDataError, match="fewer than"):
        check_contour(np.array([[0, 0], [1, 0], [1, 1]], float), "c.csv", "humerus", G["min_contour_points"])
    bowtie = np.array([[0, 0], [10, 10], [10, 0], [0, 10], [-1, 5], [-2, 3], [-1, 1], [-0.5, 0.2]], float)
    with pytest.raises(InputDataError, match="self-intersecting"):
        check_contour(bowtie, "c.csv", "humerus", G["min_contour_points"])
