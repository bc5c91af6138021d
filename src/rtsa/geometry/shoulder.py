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

* ``cor_preop`` (green in the thesis's figure): preoperative COR = the fitted head centre,
  mapped by the preoperative humerus fit;
* ``cor_postop`` (blue): postoperative COR = the implant's COR;
* ``head_centre_postop`` (red): the fitted head centre mapped by the postoperative humerus fit
  (where the anatomical head centre of the humerus is after surgery);
* d_COR = cor_postop - cor_preop, d_H = head_centre_postop - cor_postop,
  d_T = head_centre_postop - cor_preop = d_COR + d_H.
  d_H is split along the postoperative humeral axis (+ distal: prolongation) and
  perpendicular to it (+ lateral).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import shapely

from rtsa.errors import InputDataError
from rtsa.geometry.fitting import (ClavicleResult, ScanResult, fit_clavicle, magnification_values, scan_humerus,
                                   shared_fits)
from rtsa.geometry.cut import CutFamily, articular_patch, neck_at_angle, neck_axis, refit_cut, scan_cut
from rtsa.geometry.implant import intersect, midline, offset_inferior
from rtsa.geometry.mesh import decimate
from rtsa.geometry.overlap import Pose, check_contour
from rtsa.geometry.projection import View, view_angles, view_hulls
from rtsa.geometry.sphere import HumerusAxis, SphereMethod, humerus_axis
from rtsa.geometry.columns import OUTPUT_COLUMNS
from rtsa.lines import Line



@dataclass(frozen=True, kw_only=True)
class GeometrySettings:
    """Settings of the method. The values are config/config.yaml's ``geometry`` section (one field
    per key, see its comments and config/schema/geometry.schema.yaml), built with
    :meth:`from_config` / ``rtsa.geometry.pipeline.settings_from_config``; the class holds no
    second copy of them. Only the fields that are not keys of the ``geometry`` section have a
    value here: the virtual-surgery switch and its cut (off / unset: the verification stage sets
    them from config/config.yaml's ``verification`` section, thesis 4.2.11,
    :func:`rtsa.verification.virtual_surgery.virtual_settings`), and the postoperative head mask (off)."""

    rotation_increment_deg: float  # 5 = 72 views
    magnification_range_pct: tuple[float, float]  # the magnification study's observed range
    magnification_step_pct: float
    fixed_magnification_pct: float | None  # both radiographs at this M (no scan)
    clavicle_ratio_range: tuple[float, float]
    clavicle_ratio_step: float
    fixed_clavicle_ratio: float | None  # postop -> preop image scale, no scan
    postop_magnification: str  # "clavicle" (M_pre and the ratio) | "scan" (independent)
    postop_head_mask: float = 0.0  # not a config key: postop fit ignores the projected head disc of this x radius (0: off)
    postop_model: str  # postop fit against the model "full" | "resected" (head removed, resection_rule)
    resection_rule: str  # "fitted" (the cut's level and inclination fitted) | "margin" (plane at the articular margin) | "articular" (nodes near the sphere, thesis)
    cut_level_range: tuple[float, float]  # fitted: levels of the cut searched, head radii below the centre
    cut_level_step: float  # fitted: step of the level scan [head radii]
    cut_angle_range_deg: tuple[float, float]  # fitted: the cut normal's turn from the estimated neck axis [deg]
    cut_neck_shaft_angle_deg: float | None  # fitted: the family's axis at this angle to the humeral axis (None: the margin's axis)
    resection_offset_mm: float  # margin rule: the plane this far beyond the margin towards the shaft [mm]
    articular_tolerance_mm: float  # vertices this close to the fitted sphere are articular surface
    model_resection_depth: float | None  # articular rule: optional cut normal to the neck axis, x head radius below the centre
    postop_view_window_deg: float | None  # postop views within this of the preop view (None: all)
    view_selection: str  # "joint" (the pair of views within the window with the larger IoU sum) | "preop" (thesis)
    clavicle_refine_step: float | None  # refine the clavicle ratio around the best step (None: off)
    contour_outline: str  # humerus contour as "hull" (its convex hull) | "segmented" (as clicked)
    head_band_mm: float
    sphere_method: str  # "band" (every node of the head band, thesis) | "trimmed" (robust, rtsa.geometry.sphere)
    sphere_keep_fraction: float  # trimmed: least-trimmed-squares fraction of the band
    sphere_trim_k: float  # trimmed: outliers beyond this many robust SDs
    sphere_trim_floor_mm: float  # trimmed: residuals below this are never outliers
    sphere_normal_max_deg: float | None  # trimmed (and the margin rule): normal within this of radial (None: off)
    sphere_max_iterations: int  # trimmed: fits per stage at most
    distal_band_mm: tuple[float, float]
    mesh_nodes: int | None  # decimation of the given mesh (None: as given)
    surface_level: str  # CT surface: "half_maximum" (half way to the local cortex) | "threshold" (at the bone threshold, thesis)
    eccentric_offset_mm: float
    min_axis_angle_deg: float
    search: str  # "pruned" | "exhaustive"
    keep_views: int
    min_iou_humerus: float
    min_iou_clavicle: float
    min_contour_points: int
    segmentation_unit: str  # default unit of the segmentation CSVs: "px" | "mm" (the sheet's column overrides)
    stl_orientation: str  # an STL given as the CT: "rotate" into place (logged) | "refuse"
    # not geometry keys: the verification stage switches the virtual surgery on and sets its cut
    # from config verification (thesis 4.2.11); unset (None) outside it
    virtual_surgery: bool = False  # postop := preop with the head removed (thesis 4.2.11)
    virtual_cut: str | None = None  # verification.virtual_cut: "model_margin" | "neck_line"
    virtual_resection_depth: float | None = None  # neck_line: the cut this many head radii below the centre [-]
    virtual_neck_shaft_angle_deg: float | None = None  # neck_line: neck axis from the humeral axis [deg]
    virtual_cut_line: tuple[float, float, float, float] | None = None  # model_margin: point, direction [mm] in the fitted preop view's frame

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
    spacing_mm: tuple[float, float] | None = None  # (row, column) pixel spacing the points were scaled with
    spacing_source: str | None = None  # the DICOM tag (or fallback conversion) it came from


def _line_map(line: Line, fn) -> Line:
    a, b = fn(np.vstack([line.point, line.point + 10.0 * line.direction]))
    d = b - a
    return Line(a, d / np.linalg.norm(d))


@dataclass(frozen=True)
class Resection:
    """The resected humerus model (for the postoperative fit): which nodes remain, and the cut."""

    keep: np.ndarray  # boolean mask over the model's nodes
    rule: str
    neck_axis: np.ndarray | None  # unit vector from the head centre towards the articular surface
    plane_mm: float | None  # the cut plane: nodes with (v - c).n >= plane_mm are removed
    n_articular: int
    fitted: dict | None = None  # fitted rule: the cut the postoperative fit found (rtsa.geometry.cut.CutFit.as_dict)

    def as_dict(self) -> dict:
        return {"rule": self.rule, "n_nodes_kept": int(self.keep.sum()), "n_articular": self.n_articular,
                "neck_axis": None if self.neck_axis is None else self.neck_axis.tolist(), "plane_mm": self.plane_mm,
                "fitted": self.fitted}


def _articular_surface(verts: np.ndarray, axis, s: GeometrySettings, normals, edges) -> np.ndarray:
    """Nodes of the whole model on the articular surface (:func:`rtsa.geometry.cut.articular_patch`):
    within the trimmed fit's own inlier threshold (``sphere_trim_k`` robust SDs of its residuals) of
    the fitted sphere, or ``articular_tolerance_mm`` for the band fit, with the normal within
    ``sphere_normal_max_deg`` of the radial direction, the connected patch that holds most of the
    nodes the sphere was fitted to."""
    tol = axis.sphere.inlier_tol_mm if axis.sphere.inlier_tol_mm is not None else s.articular_tolerance_mm
    return articular_patch(verts, axis.sphere.centre, axis.sphere.radius, tol, normals=normals,
                           normal_max_deg=s.sphere_normal_max_deg, edges=edges, seeds=axis.articular)


def cut_family(verts: np.ndarray, axis, s: GeometrySettings, *, normals, edges) -> CutFamily:
    """The family of neck cuts of the ``fitted`` rule (:mod:`rtsa.geometry.cut`): oriented by
    ``cut_neck_shaft_angle_deg`` from the humeral axis towards the articular surface (None: the
    articular margin's axis), bounded by ``cut_level_range`` and ``cut_angle_range_deg``."""
    patch = _articular_surface(verts, axis, s, normals, edges)
    if patch.sum() < 10:
        raise ValueError("no articular surface near the fitted sphere: the neck cannot be found")
    if s.cut_neck_shaft_angle_deg is None:
        n0 = neck_axis(verts, edges, axis.sphere.centre, patch)
    else:
        n0 = neck_at_angle(verts, axis.sphere.centre, patch, axis.direction, s.cut_neck_shaft_angle_deg)
    return CutFamily(verts, edges, axis.sphere.centre, axis.sphere.radius, axis.direction, n0,
                     tuple(s.cut_level_range), tuple(s.cut_angle_range_deg))


def resection(verts: np.ndarray, axis, s: GeometrySettings, *, normals=None, edges=None) -> Resection:
    """The model nodes that remain after a resection of the head (config ``resection_rule``).

    ``margin``: the articular surface (:func:`_articular_surface`) estimates the neck
    axis n (its mean direction from the head centre c) and the articular margin (its node
    lowest along n, at height h = min (v - c).n); every node with (v - c).n >= h -
    ``resection_offset_mm`` is removed: a plane cut at the anatomical neck, normal to the neck
    axis, that takes the whole head (and whatever bone rises above that plane).

    ``articular`` (thesis): the nodes within ``articular_tolerance_mm`` of the sphere are
    removed; with ``model_resection_depth`` d, every node with (v - c).n > -d R instead, n from
    those nodes.

    ``fitted`` (default): the plane the postoperative fit starts from, normal to the articular
    margin's axis in the middle of ``cut_level_range`` (:func:`cut_family`); the fit itself finds
    the cut (:func:`_fit_postop`).
    """
    c, r = axis.sphere.centre, axis.sphere.radius
    rel = verts - c
    if s.resection_rule == "fitted":  # the plane the fit starts from (rtsa.geometry.cut)
        if edges is None:
            raise ValueError("resection_rule fitted needs the mesh's edges (the family of cuts follows them)")
        fam = cut_family(verts, axis, s, normals=normals, edges=edges)
        start = fam.middle()
        keep = fam.kept_nodes(verts, start)
        out = Resection(keep, "fitted", fam.neck, -start.level_mm, 0)
    elif s.resection_rule == "margin":
        art = _articular_surface(verts, axis, s, normals, edges)
        if art.sum() < 3:
            raise ValueError("no articular surface near the fitted sphere: the head cannot be resected")
        u = rel[art] / np.linalg.norm(rel[art], axis=1, keepdims=True)
        n = u.mean(axis=0)
        n /= np.linalg.norm(n)
        plane = float((rel[art] @ n).min()) - s.resection_offset_mm
        keep = rel @ n < plane
        out = Resection(keep, "margin", n, plane, int(art.sum()))
    elif s.resection_rule == "articular":
        dist = np.abs(np.linalg.norm(rel, axis=1) - r)
        art = dist <= s.articular_tolerance_mm
        keep, n, plane = ~art, None, None
        if s.model_resection_depth is not None and art.sum() >= 3:
            n = rel[art].mean(axis=0)
            n /= np.linalg.norm(n)
            plane = -s.model_resection_depth * r
            keep = rel @ n <= plane
        out = Resection(keep, "articular", n, plane, int(art.sum()))
    else:
        raise ValueError(f"resection_rule must be 'fitted', 'margin' or 'articular', got {s.resection_rule!r}")
    if keep.sum() < 10:
        raise ValueError("the resected model has fewer than 10 nodes")
    return out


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
    """A virtual surgery (thesis 4.2.11): the preoperative contour with the head cut off by a
    straight line; the part that holds the shaft (the fitted axis's distal point) is kept, and
    the clavicle is the preoperative one. The line (``virtual_cut``, config verification):

    * ``model_margin``: ``virtual_cut_line``, a line through the projected articular margin of
      the model the postoperative fit uses (a point and a direction in the fitted preoperative
      view's frame, set per shoulder by :func:`rtsa.verification.virtual_surgery.margin_cut`),
      mapped into the image by the preoperative pose;
    * ``neck_line``: perpendicular to the neck axis (``virtual_neck_shaft_angle_deg`` from the
      fitted humeral axis, towards medial), ``virtual_resection_depth`` x head radius from the
      fitted head centre on the shaft side.
    """
    s = settings
    centre = pose_pre.inverse(np.zeros((1, 2)))[0]
    distal = pose_pre.inverse(np.array([[0.0, 50.0]]))[0]
    if s.virtual_cut == "model_margin":
        if s.virtual_cut_line is None:
            raise ValueError("virtual_cut model_margin needs virtual_cut_line (the model's margin in the fitted view: "
                             "rtsa.verification.virtual_surgery.margin_cut)")
        px, py, dx, dy = s.virtual_cut_line
        cut_point, ahead = pose_pre.inverse(np.array([[px, py], [px + dx, py + dy]]))
        along = (ahead - cut_point) / np.linalg.norm(ahead - cut_point)
    elif s.virtual_cut == "neck_line":
        if s.virtual_resection_depth is None or s.virtual_neck_shaft_angle_deg is None:
            raise ValueError("virtual_cut neck_line needs virtual_resection_depth and virtual_neck_shaft_angle_deg "
                             "(config verification)")
        a = (distal - centre) / np.linalg.norm(distal - centre)
        medial = np.array([1.0, 0.0]) if side == "R" else np.array([-1.0, 0.0])
        ang = np.radians(s.virtual_neck_shaft_angle_deg)
        # neck axis: the distal axis rotated by the neck-shaft angle, to the medial side
        cands = [np.array([[np.cos(k * ang), -np.sin(k * ang)], [np.sin(k * ang), np.cos(k * ang)]]) @ a
                 for k in (1, -1)]
        neck = max(cands, key=lambda v: v @ medial)
        cut_point = centre - s.virtual_resection_depth * (head_radius / pose_pre.scale) * neck
        along = np.array([-neck[1], neck[0]])
    else:
        raise ValueError(f"virtual_cut must be 'model_margin' or 'neck_line', got {s.virtual_cut!r}")
    keep_dir = np.array([-along[1], along[0]])
    if (distal - cut_point) @ keep_dir < 0:
        keep_dir = -keep_dir
    big = 1e4
    half = shapely.Polygon([cut_point + big * along, cut_point + big * along + big * keep_dir,
                            cut_point - big * along + big * keep_dir, cut_point - big * along])
    kept = shapely.Polygon(pre.humerus).intersection(half)
    if kept.is_empty:
        raise ValueError("the virtual cut leaves nothing of the preoperative humerus contour")
    if kept.geom_type != "Polygon":
        kept = max(kept.geoms, key=lambda g: g.area)
    ring = np.asarray(kept.exterior.coords)[:-1]
    return RadiographInput(ring, pre.clavicle.copy(), None, None, pre.path)


@dataclass
class HumerusModel:
    """The humerus model as the fits use it: nodes, sphere and axis, and its views
    (:func:`humerus_model`)."""

    mesh: object  # the (decimated) mesh
    verts: np.ndarray
    normals: np.ndarray  # unit vertex normals (outward)
    axis: HumerusAxis
    angles: np.ndarray  # view angles, deg
    views: list[View]
    hulls: list[np.ndarray]  # the views' convex hulls (model frame)
    family: CutFamily | None = None  # resection_rule fitted: the family of neck cuts (cut_family)


def humerus_model(mesh, s: GeometrySettings) -> HumerusModel:
    """The humerus model :func:`measure_shoulder` fits: the mesh decimated to ``mesh_nodes``, its
    sphere and axis, the projected views. Built once, it can be passed to :func:`measure_shoulder`
    (``model``) for several fits of the same CT (the uncertainty stage's draws, the virtual
    surgery after its cut)."""
    if s.mesh_nodes is not None and len(mesh.vertices) > s.mesh_nodes:
        mesh = decimate(mesh, s.mesh_nodes)
    verts = np.asarray(mesh.vertices)
    normals = np.asarray(mesh.vertex_normals)
    axis = humerus_axis(verts, s.head_band_mm, tuple(s.distal_band_mm), method=sphere_method(s), normals=normals)
    angles = view_angles(s.rotation_increment_deg)
    views = view_hulls(verts, axis, s.rotation_increment_deg)
    family = None
    if s.postop_model == "resected" and s.resection_rule == "fitted":
        family = cut_family(verts, axis, s, normals=normals, edges=mesh.edges_unique)
    return HumerusModel(mesh, verts, normals, axis, angles, views, [v.hull for v in views], family)



def sphere_method(s: GeometrySettings) -> SphereMethod:
    """The articular-sphere settings of ``s`` (rtsa.geometry.sphere)."""
    return SphereMethod(s.sphere_method, s.sphere_keep_fraction, s.sphere_trim_k, s.sphere_trim_floor_mm,
                        s.sphere_normal_max_deg, s.sphere_max_iterations)


def scanned_magnifications(s: GeometrySettings) -> np.ndarray:
    """The magnifications the preoperative humerus scan tries, in %: the fixed one
    (``fixed_magnification_pct``) or the configured range and step."""
    if s.fixed_magnification_pct is not None:
        return np.array([float(s.fixed_magnification_pct)])
    return magnification_values(*s.magnification_range_pct, s.magnification_step_pct)


def _check_contours(preop: RadiographInput, postop: RadiographInput | None, s: GeometrySettings) -> None:
    """Every given humerus and clavicle contour has enough points (an input error otherwise)."""
    for name, r in (("preoperative", preop), ("postoperative", postop)):
        if r is not None:
            check_contour(r.humerus, r.path, f"{name} humerus", s.min_contour_points)
            check_contour(r.clavicle, r.path, f"{name} clavicle", s.min_contour_points)


def fit_preop(preop: RadiographInput, model: HumerusModel, mags: np.ndarray, s: GeometrySettings,
              views=None) -> ScanResult:
    """Preoperative humerus fit (4.2.7): best view, magnification and pose over every view
    (or over ``views``, indices: the pruned search then keeps ``keep_views`` in proportion to the
    share of the circle searched, at least one). ``mags``: :func:`scanned_magnifications`. This
    is the fit :func:`measure_shoulder` makes (the virtual surgery finds its cut with it first)."""
    keep = s.keep_views if views is None else max(1, round(s.keep_views * len(views) / len(model.angles)))
    return scan_humerus(_outline(preop.humerus, s), model.hulls, model.angles, mags, search=s.search,
                        keep_views=keep, min_iou=s.min_iou_humerus, views=views)


def _window(model: HumerusModel, centre_deg: float, s: GeometrySettings) -> np.ndarray | None:
    """Indices of the views within ``postop_view_window_deg`` of ``centre_deg`` (None: all views)."""
    if s.postop_view_window_deg is None or s.postop_view_window_deg >= 180:
        return None
    diff = (model.angles - centre_deg + 180.0) % 360.0 - 180.0
    return np.flatnonzero(np.abs(diff) <= s.postop_view_window_deg + 1e-9)


def _fit_clavicle(preop: RadiographInput, postop: RadiographInput, s: GeometrySettings) -> ClavicleResult:
    """Clavicle fit (4.2.8): the postoperative onto the preoperative clavicle over the mutual
    magnifications (postop image -> preop image), refined in ``clavicle_refine_step`` steps
    around the best one when that is at least as good."""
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
    return cl


def _postop_magnifications(pre_fit: ScanResult, cl: ClavicleResult, mags: np.ndarray,
                           s: GeometrySettings) -> list[float] | np.ndarray:
    """The postoperative scan's magnifications: from M_pre and the clavicle ratio, or ``mags``."""
    if s.postop_magnification == "clavicle":
        return [(1 + pre_fit.magnification_pct / 100.0) / cl.ratio * 100.0 - 100.0]
    if s.postop_magnification == "scan":
        return mags
    raise ValueError(f"postop_magnification must be 'scan' or 'clavicle', got {s.postop_magnification!r}")


def _postop_hulls(model: HumerusModel, s: GeometrySettings) -> tuple[list[np.ndarray], Resection | None]:
    """The views the postoperative contour is fitted against: the resected (or full) model's."""
    if s.postop_model == "resected":
        res = resection(model.verts, model.axis, s, normals=model.normals, edges=model.mesh.edges_unique)
        return [v.hull for v in view_hulls(model.verts[res.keep], model.axis, s.rotation_increment_deg)], res
    if s.postop_model == "full":
        return model.hulls, None
    raise ValueError(f"postop_model must be 'full' or 'resected', got {s.postop_model!r}")


def _fit_postop(postop: RadiographInput, model: HumerusModel, pre_fit: ScanResult, m_post,
                s: GeometrySettings, post_hulls=None, window="preop") -> tuple[ScanResult, list[np.ndarray], Resection | None]:
    """Postoperative humerus fit (4.2.7): against the resected (or full) model's views, within
    ``postop_view_window_deg`` of the preoperative view (``window`` "preop"; or the given view
    indices; None: every view), with the projected head masked if set. With ``resection_rule:
    fitted`` and no ``post_hulls`` given, the cut is fitted too (:func:`_fit_postop_cut`).

    Returns the fit, the model views it was fitted against and the resection (None: full model,
    or hulls given)."""
    mask = (shapely.Point(0.0, 0.0).buffer(s.postop_head_mask * model.axis.sphere.radius, quad_segs=16)
            if s.postop_head_mask > 0 else None)
    if isinstance(window, str) and window == "preop":
        window = _window(model, pre_fit.angle_deg, s)
    res = None
    contour = _outline(postop.humerus, s)
    if post_hulls is None:
        if s.postop_model == "resected" and s.resection_rule == "fitted":
            return _fit_postop_cut(contour, model, m_post, s, window, mask)
        post_hulls, res = _postop_hulls(model, s)
    post_fit = scan_humerus(contour, post_hulls, model.angles, m_post, search=s.search,
                            keep_views=s.keep_views, min_iou=s.min_iou_humerus, mask=mask, views=window)
    return post_fit, post_hulls, res


def _fit_postop_cut(contour: np.ndarray, model: HumerusModel, m_post, s: GeometrySettings, window, mask):
    """The postoperative fit with the cut fitted (:func:`rtsa.geometry.cut.scan_cut`: views and cut
    levels searched together, then level and inclination polished), at each scanned postoperative
    magnification; the best is kept."""
    fam = model.family
    if fam is None:
        raise ValueError("resection_rule fitted needs the model's family of cuts (humerus_model with these settings)")
    if mask is not None:
        raise ValueError("postop_head_mask is not used with resection_rule fitted (the cut removes the head)")
    best = None
    for m in np.atleast_1d(m_post):
        sc = scan_cut(contour, fam, model.angles, 1.0 / (1.0 + float(m) / 100.0), level_step=s.cut_level_step,
                      views=window, keep_views=CUT_KEEP_VIEWS)
        if best is None or sc.cut_fit.fit.iou > best[1].cut_fit.fit.iou:
            best = (float(m), sc)
    return _cut_result(model, s, *best)


def _cut_result(model: HumerusModel, s: GeometrySettings, m: float, sc):
    """(postoperative fit, the model's views so cut, resection) of a cut scan at magnification ``m``."""
    fam = model.family
    cf = sc.cut_fit
    hulls = fam.view_hulls(cf.cut, s.rotation_increment_deg)
    post_fit = ScanResult(sc.view_index, float(model.angles[sc.view_index]), m, cf.fit,
                          bool(cf.fit.converged and cf.fit.iou >= s.min_iou_humerus), sc.n_fits, sc.per_view_iou)
    res = Resection(fam.kept_nodes(model.verts, cf.cut), "fitted", fam.neck, -cf.cut.level_mm, 0, cf.as_dict(fam))
    return post_fit, hulls, res


CUT_KEEP_VIEWS = 4  # regions of views kept after the coarse pass of the cut scan (rtsa.geometry.cut.scan_cut)


def _fit_humerus_pair(preop: RadiographInput, postop: RadiographInput, model: HumerusModel, mags: np.ndarray,
                      cl: ClavicleResult, s: GeometrySettings):
    """Both humerus fits with the views chosen by ``view_selection``.

    ``preop`` (thesis 4.2.7): the preoperative view is the best over every view, the
    postoperative one the best within ``postop_view_window_deg`` of it.

    ``joint``: the two radiographs show the same humerus, its arm rotated by at most the window,
    so the pair of views is chosen together. The convex hull of a proximal humerus fits the
    preoperative contour almost equally well over many views (hull IoU 0.97-0.99 over most of
    the circle), so the preoperative optimum alone can be far from the arm's rotation, and the
    postoperative fit, held near it, then takes a wrong view too. The postoperative contour is
    also fitted over every view; when its best view lies outside the window of the
    preoperative one, the preoperative fit is repeated within the window of that view and the
    postoperative fit within the window of the result. Of the two pairs, the one with the
    larger sum of the two IoUs is kept (ties: the thesis's pair).

    Returns (preoperative fit, postoperative fit, postoperative model views, resection, the
    alternative pair considered or None)."""
    pre_fit = fit_preop(preop, model, mags, s)
    m_post = _postop_magnifications(pre_fit, cl, mags, s)
    fitted_cut = s.postop_model == "resected" and s.resection_rule == "fitted"
    if fitted_cut and s.view_selection == "joint" and not s.virtual_surgery:
        return _fit_pair_with_cut(preop, postop, model, mags, cl, s, pre_fit, m_post)
    if fitted_cut:  # the cut is fitted within the window of the preoperative view (_fit_postop_cut)
        post_fit, post_hulls, res = _fit_postop(postop, model, pre_fit, m_post, s)
    else:
        post_hulls, res = _postop_hulls(model, s)
        post_fit, _, _ = _fit_postop(postop, model, pre_fit, m_post, s, post_hulls=post_hulls)
    if s.view_selection == "preop" or s.virtual_surgery:
        return pre_fit, post_fit, m_post, post_hulls, res, None
    if s.view_selection != "joint":
        raise ValueError(f"view_selection must be 'joint' or 'preop', got {s.view_selection!r}")
    free, _, _ = _fit_postop(postop, model, pre_fit, m_post, s, post_hulls=post_hulls, window=None)
    near = _window(model, free.angle_deg, s)
    if near is None or pre_fit.view_index in set(near.tolist()):
        return pre_fit, post_fit, m_post, post_hulls, res, None
    pre_alt = fit_preop(preop, model, mags, s, views=near)
    m_alt = _postop_magnifications(pre_alt, cl, mags, s)
    if fitted_cut:  # the other pair's views: its own cut
        post_alt, hulls_alt, res_alt = _fit_postop(postop, model, pre_alt, m_alt, s)
    else:
        (post_alt, _, _), hulls_alt, res_alt = _fit_postop(postop, model, pre_alt, m_alt, s, post_hulls=post_hulls), \
            post_hulls, res
    thesis = {"preop_view_deg": pre_fit.angle_deg, "postop_view_deg": post_fit.angle_deg,
              "iou_sum": pre_fit.fit.iou + post_fit.fit.iou}
    alt = {"preop_view_deg": pre_alt.angle_deg, "postop_view_deg": post_alt.angle_deg,
           "iou_sum": pre_alt.fit.iou + post_alt.fit.iou}
    if fitted_cut:
        thesis["cut"], alt["cut"] = res.fitted, res_alt.fitted
    if alt["iou_sum"] > thesis["iou_sum"]:
        return pre_alt, post_alt, m_alt, hulls_alt, res_alt, {"kept": "joint", "thesis": thesis, "joint": alt}
    return pre_fit, post_fit, m_post, post_hulls, res, {"kept": "thesis", "thesis": thesis, "joint": alt}


def _fit_pair_with_cut(preop, postop, model: HumerusModel, mags, cl: ClavicleResult, s: GeometrySettings, pre_fit,
                       m_post):
    """``view_selection: joint`` with the cut fitted (:func:`_fit_humerus_pair`): the postoperative
    contour, whose cut makes its outline depend on the arm's rotation more than the whole
    humerus's does, is fitted with its cut over every view first. When its view lies within the
    window of the preoperative view, that is the pair; otherwise the preoperative fit is repeated
    within the window of the postoperative view, and the postoperative fit is polished at the
    magnification that follows from it (its view and cut refined, :func:`rtsa.geometry.cut.refit_cut`)."""
    free, free_hulls, free_res = _fit_postop(postop, model, pre_fit, m_post, s, window=None)
    near = _window(model, free.angle_deg, s)
    if near is None or pre_fit.view_index in set(near.tolist()):
        return pre_fit, free, m_post, free_hulls, free_res, None
    pre_alt = fit_preop(preop, model, mags, s, views=near)
    m_alt = _postop_magnifications(pre_alt, cl, mags, s)
    if np.allclose(np.atleast_1d(m_alt), np.atleast_1d(m_post)):
        post_alt, hulls_alt, res_alt = free, free_hulls, free_res
    else:
        post_alt, hulls_alt, res_alt = _refit_postop_cut(postop, model, free, free_res, m_alt, s)
    pairs = {"kept": "postop_first",
             "thesis": {"preop_view_deg": pre_fit.angle_deg, "iou_preop": pre_fit.fit.iou},
             "joint": {"preop_view_deg": pre_alt.angle_deg, "postop_view_deg": post_alt.angle_deg,
                       "iou_sum": pre_alt.fit.iou + post_alt.fit.iou, "cut": res_alt.fitted}}
    return pre_alt, post_alt, m_alt, hulls_alt, res_alt, pairs


def _refit_postop_cut(postop, model: HumerusModel, fit: ScanResult, res: Resection, m_post, s: GeometrySettings):
    """The postoperative fit with its cut (``fit``, ``res``) at other magnifications: level and
    inclination polished at its view and its neighbours (:func:`rtsa.geometry.cut.refit_cut`)."""
    fam = model.family
    contour = _outline(postop.humerus, s)
    cut = fam.cut(-res.plane_mm, res.fitted["angle_deg"])
    best = None
    for m in np.atleast_1d(m_post):
        sc = refit_cut(contour, fam, model.angles, 1.0 / (1.0 + float(m) / 100.0), fit.view_index, cut,
                       np.r_[fit.fit.pose.m, fit.fit.pose.alpha_deg], level_step=s.cut_level_step)
        if best is None or sc.cut_fit.fit.iou > best[1].cut_fit.fit.iou:
            best = (float(m), sc)
    return _cut_result(model, s, *best)


@dataclass(frozen=True)
class _CommonFrame:
    """Image mm -> the common frame (module doc): the preoperative radiograph at true size."""

    scale: float  # preop image mm -> true mm (the preoperative fit's scale)
    clavicle: Pose  # postop image -> preop image (the clavicle fit)

    def from_preop(self, p) -> np.ndarray:
        return self.scale * np.atleast_2d(p)

    def from_postop(self, p) -> np.ndarray:
        return self.scale * self.clavicle.apply(np.atleast_2d(p))


@dataclass
class _HumerusPoints:
    """The fitted humerus in the common frame."""

    cor_preop: np.ndarray  # the fitted head centre through the preoperative fit (preoperative COR)
    head_centre_postop: np.ndarray  # the fitted head centre through the postoperative fit
    axis_postop: np.ndarray  # unit direction of the postoperative humeral axis (+ distal)
    preop_axis: np.ndarray  # head centre and distal axis point, preoperative (2 x 2)
    postop_axis: np.ndarray  # the same, postoperative


def _humerus_points(model: HumerusModel, pose_pre: Pose, pose_post: Pose, frame: _CommonFrame) -> _HumerusPoints:
    """Head centre and axis of the model (origin and (0, axis length) in its views' frame)
    mapped by the two humerus fits into the common frame."""
    model_pts = np.array([[0.0, 0.0], [0.0, model.axis.length]])
    cor_preop = frame.from_preop(pose_pre.inverse(model_pts[:1]))[0]
    post_axis_pts = frame.from_postop(pose_post.inverse(model_pts))
    a_post = post_axis_pts[1] - post_axis_pts[0]
    a_post /= np.linalg.norm(a_post)
    pre_axis_pts = frame.from_preop(pose_pre.inverse(model_pts))
    return _HumerusPoints(cor_preop, post_axis_pts[0], a_post, pre_axis_pts, post_axis_pts)


def _implant_cor(postop: RadiographInput, glenosphere: str, frame: _CommonFrame, cor_preop: np.ndarray,
                 s: GeometrySettings) -> tuple[np.ndarray, Line | None, Line | None]:
    """Postoperative COR: the intersection of the humeral component's and the anchor's
    midlines in the common frame (the anchor axis shifted inferiorly for an eccentric glenosphere).

    Returns (COR, component axis, anchor axis); a virtual surgery has no implant and keeps the
    preoperative COR (axes None)."""
    if s.virtual_surgery:
        return cor_preop.copy(), None, None  # no implant: the COR stays
    if postop.component_edges is None or postop.anchor_edges is None:
        raise InputDataError(postop.path, "postoperative segmentation lacks the implant edge points (Counter 2-5)")
    comp = midline(*postop.component_edges)
    anch = midline(*postop.anchor_edges)
    comp_c = _line_map(comp, frame.from_postop)
    anchor_c = _line_map(anch, frame.from_postop)
    if glenosphere == "eccentric":
        anchor_c = offset_inferior(anchor_c, s.eccentric_offset_mm)
    cor_postop = intersect(comp_c, anchor_c, min_angle_deg=s.min_axis_angle_deg, path=postop.path)
    return cor_postop, comp_c, anchor_c


def _medial_direction(side: str) -> np.ndarray:
    """Medial in the common frame: +x for a right shoulder, -x for a left one."""
    return np.array([1.0, 0.0]) if side == "R" else np.array([-1.0, 0.0])


def _decomposition(cor_preop: np.ndarray, cor_postop: np.ndarray, head_centre_postop: np.ndarray,
                   axis_postop: np.ndarray, side: str) -> dict:
    """The eight outputs: d_COR = cor_postop - cor_preop, d_H = head_centre_postop -
    cor_postop (along the postoperative axis and perpendicular to it, + lateral) and
    d_T = d_COR + d_H, in medial / inferior components and as lengths."""
    medial = _medial_direction(side)
    inferior = np.array([0.0, -1.0])
    n_lat = np.array([-axis_postop[1], axis_postop[0]])
    if n_lat @ medial > 0:
        n_lat = -n_lat
    d_cor, d_h = cor_postop - cor_preop, head_centre_postop - cor_postop
    d_t = d_cor + d_h
    return {
        "cor_medial_mm": float(d_cor @ medial), "cor_inferior_mm": float(d_cor @ inferior),
        "prolongation_axial_mm": float(d_h @ axis_postop), "prolongation_lateral_mm": float(d_h @ n_lat),
        "prolongation_total_mm": float(np.linalg.norm(d_h)),
        "change_medial_mm": float(d_t @ medial), "change_inferior_mm": float(d_t @ inferior),
        "change_total_mm": float(np.linalg.norm(d_t)),
    }


def fit_problems(pre_fit, post_fit, cl, s: GeometrySettings) -> list[str]:
    """One sentence per fit that did not converge: which fit, its IoU, the threshold and the
    config key that governs it (and, for the postoperative humerus, the model it was fitted to)."""
    out = []
    post_model = (f"the resected model (geometry.resection_rule {s.resection_rule}, "
                  f"resection_offset_mm {s.resection_offset_mm:g})" if s.postop_model == "resected"
                  else "the full model (geometry.postop_model full)")
    for name, fit, iou, key, thr, extra in (
            ("preoperative humerus", pre_fit.converged, pre_fit.fit.iou, "min_iou_humerus", s.min_iou_humerus, ""),
            ("postoperative humerus", post_fit.converged, post_fit.fit.iou, "min_iou_humerus", s.min_iou_humerus,
             f", fitted against {post_model}"),
            ("clavicle", cl.converged, cl.fit.iou, "min_iou_clavicle", s.min_iou_clavicle, "")):
        if fit:
            continue
        if iou < thr:
            why = f"IoU {iou:.3f} < {thr:g} (geometry.{key})"
        else:
            why = f"the optimiser did not converge (IoU {iou:.3f}, threshold {thr:g}, geometry.{key})"
        out.append(f"{name} fit: {why}{extra}")
    return out


def _closed_outline(points, fn) -> list:
    """An outline mapped by ``fn`` into the common frame, closed, rounded to 4 decimals (for the figure)."""
    return fn(np.vstack([points, points[:1]])).round(4).tolist()


def measure_shoulder(mesh, preop: RadiographInput, postop: RadiographInput | None, *, side: str,
                     glenosphere: str, settings: GeometrySettings, model: HumerusModel | None = None,
                     preop_views=None) -> dict:
    """Run the method on one shoulder; return a JSON-serialisable dict (see module doc). A fit
    that its scans repeat is run once (:func:`rtsa.geometry.fitting.shared_fits`: same results).

    ``model``: the humerus model of ``mesh`` already built (:func:`humerus_model` with the same
    settings; ``mesh`` is then not read and may be None). ``preop_views``: view indices the
    preoperative fit searches instead of every view (the uncertainty stage's window around a
    shoulder's own solution), each refined as the full search would (``keep_views`` as
    configured); the postoperative view is then the best within ``postop_view_window_deg`` of the
    preoperative one (the thesis's rule: the joint rule's alternative pair would search the views
    left out)."""
    with shared_fits():
        return _measure_shoulder(mesh, preop, postop, side=side, glenosphere=glenosphere, settings=settings,
                                 model=model, preop_views=preop_views)


def _fit_preop_views(preop: RadiographInput, model: HumerusModel, mags: np.ndarray, s: GeometrySettings,
                     views) -> ScanResult:
    """The preoperative fit over the given view indices, ``keep_views`` as configured."""
    return scan_humerus(_outline(preop.humerus, s), model.hulls, model.angles, mags, search=s.search,
                        keep_views=s.keep_views, min_iou=s.min_iou_humerus, views=views)


def _measure_shoulder(mesh, preop: RadiographInput, postop: RadiographInput | None, *, side: str,
                      glenosphere: str, settings: GeometrySettings, model: HumerusModel | None = None,
                      preop_views=None) -> dict:
    if side not in ("L", "R"):
        raise ValueError(f"side must be L or R, got {side!r}")
    if glenosphere not in ("concentric", "eccentric"):
        raise ValueError(f"glenosphere must be concentric or eccentric, got {glenosphere!r}")
    s = settings
    if model is None:
        model = humerus_model(mesh, s)
    mags = scanned_magnifications(s)
    _check_contours(preop, postop, s)
    joint = None
    if preop_views is not None and set(int(v) for v in preop_views) >= set(range(len(model.angles))):
        preop_views = None  # every view: the full search (with the joint view choice as configured)
    if preop_views is not None and s.virtual_surgery:
        raise ValueError("preop_views restricts a measured shoulder's fit, not the virtual surgery")
    if s.virtual_surgery:
        pre_fit = fit_preop(preop, model, mags, s)
        postop = virtual_postop(preop, pre_fit.fit.pose, model.axis.sphere.radius, side, s)
        cl = _fit_clavicle(preop, postop, s)
        m_post = _postop_magnifications(pre_fit, cl, mags, s)
        post_fit, post_hulls, res = _fit_postop(postop, model, pre_fit, m_post, s)
    elif postop is None:
        raise ValueError("postop segmentation is required unless virtual_surgery is set")
    elif preop_views is not None:
        pre_fit = _fit_preop_views(preop, model, mags, s, list(preop_views))
        cl = _fit_clavicle(preop, postop, s)
        m_post = _postop_magnifications(pre_fit, cl, mags, s)
        post_fit, post_hulls, res = _fit_postop(postop, model, pre_fit, m_post, s)
    else:
        cl = _fit_clavicle(preop, postop, s)
        pre_fit, post_fit, m_post, post_hulls, res, joint = _fit_humerus_pair(preop, postop, model, mags, cl, s)
    pose_pre = pre_fit.fit.pose
    pose_post = post_fit.fit.pose
    frame = _CommonFrame(pose_pre.scale, cl.fit.pose)
    hp = _humerus_points(model, pose_pre, pose_post, frame)
    cor_postop, comp_c, anchor_c = _implant_cor(postop, glenosphere, frame, hp.cor_preop, s)
    out = _decomposition(hp.cor_preop, cor_postop, hp.head_centre_postop, hp.axis_postop, side)
    converged = bool(pre_fit.converged and post_fit.converged and cl.converged)
    problems = [w for w, f in (("preoperative humerus", pre_fit.converged),
                               ("postoperative humerus", post_fit.converged), ("clavicle", cl.converged)) if not f]
    details = fit_problems(pre_fit, post_fit, cl, s)
    scanned = m_post if s.postop_magnification == "clavicle" else mags
    axis, verts = model.axis, model.verts
    hull_pre = pose_pre.inverse(model.hulls[pre_fit.view_index])
    hull_post = pose_post.inverse(post_hulls[post_fit.view_index])
    return {
        "results": out,
        "converged": converged,
        "not_converged": problems,
        "not_converged_detail": details,
        "settings": {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(s).items()},
        "side": side,
        "glenosphere": glenosphere,
        "mesh": {"n_nodes": int(len(verts)), "n_faces": int(len(model.mesh.faces))},
        "sphere": {"centre_mm": axis.sphere.centre.tolist(), "radius_mm": axis.sphere.radius,
                   "rms_residual_mm": axis.sphere.rms_residual, "n_points": axis.sphere.n_points},
        "axis": {"distal_point_mm": axis.distal.tolist(), "direction": axis.direction.tolist(),
                 "length_mm": axis.length},
        "n_views": int(len(model.views)),
        "magnifications_scanned_pct": [float(m) for m in np.atleast_1d(scanned)],
        "sphere_method": s.sphere_method,
        "resection": None if res is None else res.as_dict(),
        "preop_fit": pre_fit.as_dict(),
        "postop_fit": post_fit.as_dict(),
        "view_selection": {"rule": s.view_selection, "pairs": joint},
        "clavicle_fit": cl.as_dict(),
        "points_mm": {"cor_preop": hp.cor_preop.tolist(), "cor_postop": cor_postop.tolist(),
                      "head_centre_postop": hp.head_centre_postop.tolist(),
                      "axis_postop_direction": hp.axis_postop.tolist(),
                      "medial_direction": _medial_direction(side).tolist()},
        "outlines_mm": {
            "preop_humerus": _closed_outline(preop.humerus, frame.from_preop),
            "preop_model": _closed_outline(hull_pre, frame.from_preop),
            "postop_humerus": _closed_outline(postop.humerus, frame.from_postop),
            "postop_model": _closed_outline(hull_post, frame.from_postop),
            "preop_clavicle": _closed_outline(preop.clavicle, frame.from_preop),
            "postop_clavicle": _closed_outline(postop.clavicle, frame.from_postop),
            "preop_axis": hp.preop_axis.tolist(),
            "postop_axis": hp.postop_axis.tolist(),
            "component_axis": None if comp_c is None else [comp_c.point.tolist(), comp_c.direction.tolist()],
            "anchor_axis": None if anchor_c is None else [anchor_c.point.tolist(), anchor_c.direction.tolist()],
        },
    }


__all__ = ["GeometrySettings", "RadiographInput", "HumerusModel", "measure_shoulder", "humerus_model", "fit_preop",
           "scanned_magnifications", "resection", "virtual_postop", "OUTPUT_COLUMNS"]
