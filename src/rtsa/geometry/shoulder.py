"""The per-shoulder method (thesis 4.2.3-4.2.10) as one library call.

:func:`measure_shoulder` takes the humerus mesh, the two radiographs' segmentations (in image
mm) and the shoulder's side and glenosphere, and returns every number of the method: sphere,
axis, chosen views, magnifications, poses, fit scores, both CORs, d_COR, d_H, d_T, and the
outlines of the shoulder complex in the common frame (for the figure). Its settings are
arguments (:class:`GeometrySettings`), so the verification and sensitivity analyses call it
with one setting changed at a time. See docs/geometry.md for the frames and signs.

Common frame: the preoperative radiograph at true size, ``C = (image mm) / (1 + M_pre/100)``,
x to the image's right, y up. The postoperative radiograph is brought into it by the clavicle
fit (similarity transform postop image -> preop image). Medial = +x for a right shoulder,
-x for a left one (AP view, patient's right on the image's left); inferior = -y.

* green: preoperative COR = the fitted head centre, mapped by the preoperative humerus fit;
* blue: postoperative COR = the implant's COR;
* red: the fitted head centre mapped by the postoperative humerus fit (where the anatomical
  head centre of the humerus is after surgery);
* d_COR = blue - green, d_H = red - blue, d_T = red - green = d_COR + d_H.
  d_H is split along the postoperative humeral axis (+ distal: prolongation) and
  perpendicular to it (+ lateral).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace

import numpy as np
import shapely

from rtsa.errors import InputDataError
from rtsa.geometry.fitting import fit_clavicle, magnification_values, scan_humerus
from rtsa.geometry.implant import intersect, midline, offset_inferior
from rtsa.geometry.mesh import decimate
from rtsa.geometry.overlap import Pose, check_contour
from rtsa.geometry.projection import view_angles, view_hulls
from rtsa.geometry.sphere import humerus_axis
from rtsa.lines import Line

OUTPUT_COLUMNS = ["cor_medial_mm", "cor_inferior_mm", "prolongation_axial_mm", "prolongation_lateral_mm",
                  "prolongation_total_mm", "change_medial_mm", "change_inferior_mm", "change_total_mm"]


@dataclass(frozen=True, kw_only=True)
class GeometrySettings:
    """Settings of the method. The values are config/config.yaml's ``geometry`` section (one field
    per key, see its comments and config/schema/geometry.schema.yaml), built with
    :meth:`from_config` / ``rtsa.geometry.pipeline.settings_from_config``; the class holds no
    second copy of them. Only the four fields that are not config keys have a value here: the
    virtual-surgery switch (set by the verification stage, thesis 4.2.11), its cut, and the
    postoperative head mask (off)."""

    rotation_increment_deg: float  # 5 = 72 views
    magnification_range_pct: tuple[float, float]  # the magnification study's observed range
    magnification_step_pct: float
    fixed_magnification_pct: float | None  # both radiographs at this M (no scan)
    clavicle_ratio_range: tuple[float, float]
    clavicle_ratio_step: float
    fixed_clavicle_ratio: float | None  # postop -> preop image scale, no scan
    postop_magnification: str  # "clavicle" (M_pre and the ratio) | "scan" (independent)
    postop_head_mask: float = 0.0  # not a config key: postop fit ignores the projected head disc of this x radius (0: off)
    postop_model: str  # postop fit against the model "full" | "resected" (articular surface removed)
    articular_tolerance_mm: float  # vertices this close to the fitted sphere are articular surface
    model_resection_depth: float | None  # optional model cut perpendicular to the neck axis, x head radius below the centre
    postop_view_window_deg: float | None  # postop views within this of the preop view (None: all)
    clavicle_refine_step: float | None  # refine the clavicle ratio around the best step (None: off)
    contour_outline: str  # humerus contour as "hull" (its convex hull) | "segmented" (as clicked)
    head_band_mm: float
    distal_band_mm: tuple[float, float]
    mesh_nodes: int | None  # decimation of the given mesh (None: as given)
    eccentric_offset_mm: float
    min_axis_angle_deg: float
    search: str  # "pruned" | "exhaustive"
    keep_views: int
    min_iou_humerus: float
    min_iou_clavicle: float
    min_contour_points: int
    # not config keys: the verification stage switches the virtual surgery on (thesis 4.2.11)
    virtual_surgery: bool = False  # postop := preop with the head removed (thesis 4.2.11)
    virtual_resection_mm: float = 0.3  # the cut: this fraction of the head radius from its centre
    virtual_neck_shaft_angle_deg: float = 135.0

    @classmethod
    def from_config(cls, cfg: dict, **override) -> "GeometrySettings":
        known = {f for f in cls.__dataclass_fields__}
        kw = {k: (tuple(v) if isinstance(v, list) else v) for k, v in cfg.items() if k in known}
        kw.update(override)
        return cls(**kw)


@dataclass
class RadiographInput:
    """One radiograph's segmentation in image mm (x right, y up)."""

    humerus: np.ndarray
    clavicle: np.ndarray
    component_edges: tuple[np.ndarray, np.ndarray] | None = None
    anchor_edges: tuple[np.ndarray, np.ndarray] | None = None
    path: str | None = None


def _sim_apply(pose: Pose, p):
    return pose.apply(np.atleast_2d(p))


def _line_map(line: Line, fn) -> Line:
    a, b = fn(np.vstack([line.point, line.point + 10.0 * line.direction]))
    d = b - a
    return Line(a, d / np.linalg.norm(d))


def resected_nodes(verts: np.ndarray, axis, s: GeometrySettings) -> np.ndarray:
    """Model nodes that remain after a resection of the head (for the postoperative fit).

    The articular surface = nodes within ``articular_tolerance_mm`` of the fitted sphere; its
    mean direction from the centre estimates the neck axis n. With ``model_resection_depth`` d,
    every node with (v - c).n > -d R is removed (a cut at the anatomical neck, perpendicular to
    the neck axis); with d = None, the articular nodes only.
    """
    c, r = axis.sphere.centre, axis.sphere.radius
    rel = verts - c
    dist = np.abs(np.linalg.norm(rel, axis=1) - r)
    art = dist <= s.articular_tolerance_mm
    keep = ~art
    if s.model_resection_depth is not None and art.sum() >= 3:
        n = rel[art].mean(axis=0)
        n /= np.linalg.norm(n)
        keep = rel @ n <= -s.model_resection_depth * r
    if keep.sum() < 10:
        raise ValueError("the resected model has fewer than 10 nodes")
    return verts[keep]


def _outline(points: np.ndarray, s: GeometrySettings) -> np.ndarray:
    """The humerus contour as fitted: its convex hull (default) or as segmented.

    The model's projections are convex hulls (thesis 4.2.6), while the operator traces the
    bone's outline, which is concave between head and shaft; comparing the hull of the
    model with the hull of the contour compares like with like, so neither the pose nor the
    magnification is pulled by the concavity (docs/geometry.md).
    """
    if s.contour_outline == "segmented":
        return points
    if s.contour_outline != "hull":
        raise ValueError(f"contour_outline must be 'hull' or 'segmented', got {s.contour_outline!r}")
    return np.asarray(shapely.MultiPoint(points).convex_hull.exterior.coords)[:-1]


def virtual_postop(pre: RadiographInput, pose_pre: Pose, head_radius: float, side: str,
                   settings: GeometrySettings) -> RadiographInput:
    """A virtual surgery (thesis 4.2.11): the preoperative contour with the head cut off.

    The cut is a straight line perpendicular to the neck axis (at the configured neck-shaft
    angle from the fitted humeral axis, towards medial), ``virtual_resection_mm`` x head
    radius from the fitted head centre on the shaft side; the clavicle is the preoperative one.
    """
    centre = pose_pre.inverse(np.zeros((1, 2)))[0]
    distal = pose_pre.inverse(np.array([[0.0, 50.0]]))[0]
    a = (distal - centre) / np.linalg.norm(distal - centre)
    medial = np.array([1.0, 0.0]) if side == "R" else np.array([-1.0, 0.0])
    ang = np.radians(settings.virtual_neck_shaft_angle_deg)
    # neck axis: the distal axis rotated by the neck-shaft angle, to the medial side
    cands = [np.array([[np.cos(s * ang), -np.sin(s * ang)], [np.sin(s * ang), np.cos(s * ang)]]) @ a for s in (1, -1)]
    neck = max(cands, key=lambda v: v @ medial)
    r_img = head_radius / pose_pre.scale
    cut_point = centre - settings.virtual_resection_mm * r_img * neck
    poly = shapely.Polygon(pre.humerus)
    big = 1e4
    t = np.array([-neck[1], neck[0]])
    half = shapely.Polygon([cut_point + big * t, cut_point + big * t - big * neck,
                            cut_point - big * t - big * neck, cut_point - big * t])
    kept = poly.intersection(half)
    if kept.geom_type != "Polygon":
        kept = max(kept.geoms, key=lambda g: g.area)
    ring = np.asarray(kept.exterior.coords)[:-1]
    return RadiographInput(ring, pre.clavicle.copy(), None, None, pre.path)


def measure_shoulder(mesh, preop: RadiographInput, postop: RadiographInput | None, *, side: str,
                     glenosphere: str, settings: GeometrySettings) -> dict:
    """Run the method on one shoulder; return a JSON-serialisable dict (see module doc)."""
    if side not in ("L", "R"):
        raise ValueError(f"side must be L or R, got {side!r}")
    if glenosphere not in ("concentric", "eccentric"):
        raise ValueError(f"glenosphere must be concentric or eccentric, got {glenosphere!r}")
    s = settings
    if s.mesh_nodes is not None and len(mesh.vertices) > s.mesh_nodes:
        mesh = decimate(mesh, s.mesh_nodes)
    verts = np.asarray(mesh.vertices)
    axis = humerus_axis(verts, s.head_band_mm, tuple(s.distal_band_mm))
    angles = view_angles(s.rotation_increment_deg)
    views = view_hulls(verts, axis, s.rotation_increment_deg)
    hulls = [v.hull for v in views]
    if s.fixed_magnification_pct is not None:
        mags = np.array([float(s.fixed_magnification_pct)])
    else:
        mags = magnification_values(*s.magnification_range_pct, s.magnification_step_pct)
    for name, r in (("preoperative", preop), ("postoperative", postop)):
        if r is not None:
            check_contour(r.humerus, r.path, f"{name} humerus", s.min_contour_points)
            check_contour(r.clavicle, r.path, f"{name} clavicle", s.min_contour_points)
    pre_fit = scan_humerus(_outline(preop.humerus, s), hulls, angles, mags, search=s.search, keep_views=s.keep_views,
                           min_iou=s.min_iou_humerus)
    pose_pre = pre_fit.fit.pose
    if s.virtual_surgery:
        postop = virtual_postop(preop, pose_pre, axis.sphere.radius, side, s)
    elif postop is None:
        raise ValueError("postop segmentation is required unless virtual_surgery is set")
    # clavicle: postop image -> preop image
    if s.fixed_clavicle_ratio is not None:
        ratios = np.array([float(s.fixed_clavicle_ratio)])
    else:
        ratios = magnification_values(*s.clavicle_ratio_range, s.clavicle_ratio_step)
    cl = fit_clavicle(postop.clavicle, preop.clavicle, ratios, min_iou=s.min_iou_clavicle)
    if s.clavicle_refine_step and len(ratios) > 1:
        step = ratios[1] - ratios[0]
        fine = np.arange(cl.ratio - step, cl.ratio + step + 1e-12, s.clavicle_refine_step)
        fine = fine[(fine >= ratios[0] - 1e-12) & (fine <= ratios[-1] + 1e-12)]
        cl2 = fit_clavicle(postop.clavicle, preop.clavicle, fine, min_iou=s.min_iou_clavicle)
        if cl2.fit.iou >= cl.fit.iou:
            cl = cl2
    if s.postop_magnification == "clavicle":
        m_post = [(1 + pre_fit.magnification_pct / 100.0) / cl.ratio * 100.0 - 100.0]
    elif s.postop_magnification == "scan":
        m_post = mags
    else:
        raise ValueError(f"postop_magnification must be 'scan' or 'clavicle', got {s.postop_magnification!r}")
    mask = (shapely.Point(0.0, 0.0).buffer(s.postop_head_mask * axis.sphere.radius, quad_segs=16)
            if s.postop_head_mask > 0 else None)
    window = None
    if s.postop_view_window_deg is not None and s.postop_view_window_deg < 180:
        diff = (angles - pre_fit.angle_deg + 180.0) % 360.0 - 180.0
        window = np.flatnonzero(np.abs(diff) <= s.postop_view_window_deg + 1e-9)
    if s.postop_model == "resected":
        post_hulls = [v.hull for v in view_hulls(resected_nodes(verts, axis, s), axis, s.rotation_increment_deg)]
    elif s.postop_model == "full":
        post_hulls = hulls
    else:
        raise ValueError(f"postop_model must be 'full' or 'resected', got {s.postop_model!r}")
    post_fit = scan_humerus(_outline(postop.humerus, s), post_hulls, angles, m_post, search=s.search, keep_views=s.keep_views,
                            min_iou=s.min_iou_humerus, mask=mask, views=window)
    pose_post, pose_cl = post_fit.fit.pose, cl.fit.pose
    k = pose_pre.scale  # preop image mm -> true mm

    def pre_to_c(p):
        return k * np.atleast_2d(p)

    def post_to_c(p):
        return k * pose_cl.apply(np.atleast_2d(p))

    model_pts = np.array([[0.0, 0.0], [0.0, axis.length]])
    green = pre_to_c(pose_pre.inverse(model_pts[:1]))[0]
    post_axis_pts = post_to_c(pose_post.inverse(model_pts))
    red = post_axis_pts[0]
    a_post = post_axis_pts[1] - post_axis_pts[0]
    a_post /= np.linalg.norm(a_post)
    pre_axis_pts = pre_to_c(pose_pre.inverse(model_pts))
    # implant COR
    if s.virtual_surgery:
        blue = green.copy()  # no implant: the COR stays
        comp_c = anchor_c = None
    else:
        if postop.component_edges is None or postop.anchor_edges is None:
            raise InputDataError(postop.path, "postoperative segmentation lacks the implant edge points (Counter 2-5)")
        comp = midline(*postop.component_edges)
        anch = midline(*postop.anchor_edges)
        comp_c = _line_map(comp, post_to_c)
        anchor_c = _line_map(anch, post_to_c)
        if glenosphere == "eccentric":
            anchor_c = offset_inferior(anchor_c, s.eccentric_offset_mm)
        blue = intersect(comp_c, anchor_c, min_angle_deg=s.min_axis_angle_deg, path=postop.path)
    medial = np.array([1.0, 0.0]) if side == "R" else np.array([-1.0, 0.0])
    inferior = np.array([0.0, -1.0])
    n_lat = np.array([-a_post[1], a_post[0]])
    if n_lat @ medial > 0:
        n_lat = -n_lat
    d_cor, d_h = blue - green, red - blue
    d_t = d_cor + d_h
    out = {
        "cor_medial_mm": float(d_cor @ medial), "cor_inferior_mm": float(d_cor @ inferior),
        "prolongation_axial_mm": float(d_h @ a_post), "prolongation_lateral_mm": float(d_h @ n_lat),
        "prolongation_total_mm": float(np.linalg.norm(d_h)),
        "change_medial_mm": float(d_t @ medial), "change_inferior_mm": float(d_t @ inferior),
        "change_total_mm": float(np.linalg.norm(d_t)),
    }
    converged = bool(pre_fit.converged and post_fit.converged and cl.converged)
    problems = [w for w, f in (("preoperative humerus", pre_fit.converged), ("postoperative humerus", post_fit.converged),
                               ("clavicle", cl.converged)) if not f]

    def outline_c(points, fn):
        return fn(np.vstack([points, points[:1]])).round(4).tolist()

    hull_pre = pose_pre.inverse(hulls[pre_fit.view_index])
    hull_post = pose_post.inverse(post_hulls[post_fit.view_index])
    return {
        "results": out,
        "converged": converged,
        "not_converged": problems,
        "settings": {k2: (list(v) if isinstance(v, tuple) else v) for k2, v in asdict(s).items()},
        "side": side,
        "glenosphere": glenosphere,
        "mesh": {"n_nodes": int(len(verts)), "n_faces": int(len(mesh.faces))},
        "sphere": {"centre_mm": axis.sphere.centre.tolist(), "radius_mm": axis.sphere.radius,
                   "rms_residual_mm": axis.sphere.rms_residual, "n_points": axis.sphere.n_points},
        "axis": {"distal_point_mm": axis.distal.tolist(), "direction": axis.direction.tolist(),
                 "length_mm": axis.length},
        "n_views": int(len(views)),
        "magnifications_scanned_pct": [float(m) for m in np.atleast_1d(m_post if s.postop_magnification == "clavicle" else mags)],
        "preop_fit": pre_fit.as_dict(),
        "postop_fit": post_fit.as_dict(),
        "clavicle_fit": cl.as_dict(),
        "points_mm": {"cor_preop": green.tolist(), "cor_postop": blue.tolist(), "head_centre_postop": red.tolist(),
                      "axis_postop_direction": a_post.tolist(), "medial_direction": medial.tolist()},
        "outlines_mm": {
            "preop_humerus": outline_c(preop.humerus, pre_to_c),
            "preop_model": outline_c(hull_pre, pre_to_c),
            "postop_humerus": outline_c(postop.humerus, post_to_c),
            "postop_model": outline_c(hull_post, post_to_c),
            "preop_clavicle": outline_c(preop.clavicle, pre_to_c),
            "postop_clavicle": outline_c(postop.clavicle, post_to_c),
            "preop_axis": pre_axis_pts.tolist(),
            "postop_axis": post_axis_pts.tolist(),
            "component_axis": None if comp_c is None else [comp_c.point.tolist(), comp_c.direction.tolist()],
            "anchor_axis": None if anchor_c is None else [anchor_c.point.tolist(), anchor_c.direction.tolist()],
        },
    }


__all__ = ["GeometrySettings", "RadiographInput", "measure_shoulder", "virtual_postop", "OUTPUT_COLUMNS",
           "replace", "field"]
