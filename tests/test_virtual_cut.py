"""The virtual surgery's cut (config verification.virtual_cut, docs/verification.md): the line
through the model's projected articular margin (model_margin) on an analytic shoulder whose head
is a spherical cap on a neck, the thesis's fixed neck line, and that the config keys are honoured."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import shapely
from conftest import _clavicle, _rotz, _sim, cheap_settings, geometry_run_kw, load_config, write_case_files

from rtsa.geometry.overlap import Pose
from rtsa.geometry.shoulder import RadiographInput, measure_shoulder, virtual_postop
from rtsa.verification import targets
from rtsa.verification.virtual_surgery import (
    cut_config,
    margin_cut,
    margin_line,
    run_virtual_surgery,
    virtual_settings,
)

CUT = cut_config(load_config()["verification"])
HEAD_R = 22.0
# the method recovers a zero shift on the analytic shoulder within this [mm] (its voxel step is 2 mm)
ZERO_TOL_MM = 1.5


def _capsule(p, a, b, r):
    a, b = np.asarray(a, float), np.asarray(b, float)
    ab = b - a
    t = np.clip(((p - a) @ ab) / (ab @ ab), 0, 1)
    return np.linalg.norm(p - (a + t[..., None] * ab), axis=-1) - r


def _sdf(p):
    """A left proximal humerus, +z superior: the articular surface is the cap of a sphere (radius
    HEAD_R, centre at the origin) about a neck axis 135 deg from the distal axis (medial = -x),
    its base 0.15 radii below the centre; a metaphysis, a shaft and a greater tuberosity."""
    g = np.radians(45.0)
    n = np.array([-np.sin(g), 0.0, np.cos(g)])
    head = np.maximum(np.linalg.norm(p, axis=-1) - HEAD_R, -0.15 * HEAD_R - p @ n)
    meta = _capsule(p, [4.0, 0, -8.0], [6.0, 0, -45.0], 12.0)
    shaft = _capsule(p, [6.0, 0, -30.0], [6.0, 0, -150.0], 11.0)
    tub = (np.linalg.norm((p - np.array([16.0, 6.0, -6.0])) / np.array([8.0, 8.0, 12.0]), axis=-1) - 1) * 8.0
    return np.maximum(np.minimum.reduce([head, meta, shaft, tub]), -140.0 - p[..., 2])


@pytest.fixture(scope="module")
def capped_mesh():
    import trimesh
    from skimage.measure import marching_cubes

    step = 2.0
    xs, ys, zs = np.arange(-30, 34, step), np.arange(-28, 30, step), np.arange(-144, 28, step)
    g = np.stack(np.meshgrid(xs, ys, zs, indexing="ij"), -1)
    v, f, _, _ = marching_cubes(_sdf(g), 0.0, spacing=(step,) * 3)
    return trimesh.Trimesh(v + [xs[0], ys[0], zs[0]], f, process=True)


def _silhouette_preop(mesh, rot_deg: float) -> RadiographInput:
    """The preoperative AP radiograph as an operator traces it: the outline of the projected
    surface (concave between head and shaft), at 12 % magnification, shifted."""
    p = (np.asarray(mesh.vertices) @ _rotz(rot_deg).T)[:, [0, 2]]
    tri = shapely.polygons(p[np.asarray(mesh.faces)])
    out = shapely.union_all(tri[shapely.area(tri) > 1e-9]).buffer(0)
    if out.geom_type != "Polygon":
        out = max(out.geoms, key=lambda g: g.area)
    ring = np.asarray(out.simplify(0.2).exterior.coords)[:-1]
    t = np.array([120.0, -80.0])
    return RadiographInput(_sim(ring, 12.0, 0, t), _sim(_clavicle(), 12.0, 0, t))


def _virtual(mesh, pre, cut: str, **settings):
    # the postoperative fit in the preoperative view: the shift then measures the cut alone
    s = virtual_settings(cheap_settings(rotation_increment_deg=10.0, keep_views=4, postop_view_window_deg=0.0,
                                        **settings), {**CUT, "virtual_cut": cut})
    if cut == "model_margin":
        s, _, model = margin_cut(mesh, pre, s, CUT["margin_outline_tolerance_mm"])
        # the cut's humerus model is the one the measurement fits (not built again)
        return measure_shoulder(None, pre, None, side="L", glenosphere="concentric", settings=s, model=model)
    return measure_shoulder(mesh, pre, None, side="L", glenosphere="concentric", settings=s)


@pytest.mark.parametrize("rule", ["fitted", "articular"])
@pytest.mark.parametrize("rot_deg", [0.0, 20.0])
def test_the_model_margin_cut_converges_and_recovers_a_zero_shift(capped_mesh, rot_deg, rule):
    pre = _silhouette_preop(capped_mesh, rot_deg)
    res = _virtual(capped_mesh, pre, "model_margin", resection_rule=rule)
    assert res["converged"], res["not_converged_detail"]
    assert res["results"]["change_total_mm"] < ZERO_TOL_MM
    line = res["settings"]["virtual_cut_line"]
    assert line is not None and np.hypot(line[2], line[3]) == pytest.approx(1.0)
    if rule == "articular":  # the fitted rule fits its cut to either line
        # the cut is consistent with the resected model: it fits better than the fixed neck line
        neck = _virtual(capped_mesh, pre, "neck_line", resection_rule=rule)
        assert res["postop_fit"]["iou"] > neck["postop_fit"]["iou"]


def test_margin_line_is_the_chord_where_the_resection_bridges_the_dome():
    """Full outline: a head circle on a shaft (+y distal); resected: the circle cut at y = -4."""
    a = np.linspace(0, 2 * np.pi, 721)
    circle = HEAD_R / 2 * np.column_stack([np.cos(a), np.sin(a)])
    shaft = np.array([[-6.0, 0], [6, 0], [6, 60], [-6, 60]])
    full = np.asarray(shapely.MultiPoint(np.vstack([circle, shaft])).convex_hull.exterior.coords)[:-1]
    kept = np.asarray(shapely.MultiPoint(np.vstack([circle[circle[:, 1] >= -4.0], shaft]))
                      .convex_hull.exterior.coords)[:-1]
    point, direction = margin_line(full, kept, HEAD_R / 2, 0.5)
    assert point[1] == pytest.approx(-4.0, abs=0.1) and abs(point[0]) < 0.5
    assert abs(direction[1]) < 1e-3
    with pytest.raises(ValueError, match="no articular margin"):
        margin_line(full, full, HEAD_R / 2, 0.5)


def _square_case():
    """A 40 x 40 mm contour around a head centre at (0, 0) of the image, axis distal = -y."""
    sq = np.array([[-20.0, -20], [20, -20], [20, 20], [-20, 20]])
    pose = Pose(1.0, 180.0, np.zeros(2), np.zeros(2))  # model +y (distal) -> image -y
    return RadiographInput(sq, sq.copy()), pose


def test_virtual_postop_follows_the_configured_cut():
    pre, pose = _square_case()
    base = cheap_settings()

    def area(**cut):
        s = virtual_settings(base, {**CUT, **cut})
        return shapely.Polygon(virtual_postop(pre, pose, 10.0, "R", s).humerus).area

    # neck_line: deeper cuts keep less; the angle turns the line
    assert area(virtual_cut="neck_line", neck_resection_depth=0.6) < area(virtual_cut="neck_line",
                                                                          neck_resection_depth=0.0)
    assert area(virtual_cut="neck_line", neck_shaft_angle_deg=135.0) != pytest.approx(
        area(virtual_cut="neck_line", neck_shaft_angle_deg=150.0))
    # model_margin: the line given in the model frame (here y = 5 mm distal, i.e. image y = -5)
    s = virtual_settings(base, {**CUT, "virtual_cut": "model_margin"})
    with pytest.raises(ValueError, match="virtual_cut_line"):
        virtual_postop(pre, pose, 10.0, "R", s)
    from dataclasses import replace

    ring = virtual_postop(pre, pose, 10.0, "R", replace(s, virtual_cut_line=(0.0, 5.0, 1.0, 0.0))).humerus
    assert ring[:, 1].max() == pytest.approx(-5.0) and shapely.Polygon(ring).area == pytest.approx(40 * 15)


def test_the_shoulder_job_runs_the_cut_of_the_config(tmp_path):
    cfg = load_config()
    assert targets.virtual_cut(cfg) == {k: cfg["verification"][k] for k in
                                        ("virtual_cut", "neck_resection_depth", "neck_shaft_angle_deg",
                                         "margin_outline_tolerance_mm")}
    sheet = write_case_files(tmp_path / "data", 1)
    row = pd.read_csv(sheet, sep="\t").iloc[0].to_dict()
    for cut in ("model_margin", "neck_line"):
        out = run_virtual_surgery(row, sheet.parent, cheap_settings(), "A", cut={**CUT, "virtual_cut": cut},
                                  **geometry_run_kw())
        got = out["result"]["settings"]
        assert got["virtual_cut"] == cut
        assert (got["virtual_cut_line"] is not None) == (cut == "model_margin")
        assert got["virtual_resection_depth"] == CUT["neck_resection_depth"]
