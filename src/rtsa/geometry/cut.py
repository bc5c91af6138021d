"""The resection measured from the postoperative outline: the humerus model cut by a plane whose
level and inclination the postoperative fit finds (config ``geometry.resection_rule: fitted``;
docs/geometry.md, "The resection measured, not assumed").

The surgeon removes the head with a plane cut across the neck. Where (how far below the head
centre) and at which angle is the surgeon's choice - cutting guides are set at neck-shaft angles of
135-155 deg, and the cut is lowered for a deformed or eroded head - so the postoperative model
assumes neither: the plane is a parameter of the postoperative fit.

**The family of cuts** (:class:`CutFamily`): a plane normal to ``n(phi)``, the estimated neck axis
``n0`` turned by ``phi`` in the plane of the neck and humeral axes (+ = away from the distal
humeral axis: a larger neck-shaft angle of the cut), ``level`` mm below the head centre along
``n(phi)``. The model so cut keeps the nodes with ``(v - c) . n(phi) <= -level`` and the points
where the mesh's edges cross the plane (the section), so its outline moves continuously with the
plane. The version of the cut (its turn about the humeral axis) is ``n0``'s: an AP film shows it
only through the width of the section's projection, which the arm's rotation (the view) sets too.

**n0** (:func:`neck_at_angle`, config ``cut_neck_shaft_angle_deg``, default 135 deg): the axis at
the adult neck-shaft angle from the distal humeral axis, turned about it towards the articular
patch's mean direction (the head's version); the fitted inclination takes up the shoulder's own
angle. The alternative (``null``, :func:`neck_axis`) is the normal of the plane through the outer
rim of the articular patch (:func:`articular_patch`: the connected nodes on the fitted sphere
whose normals are radial), i.e. of the articular margin; where the head's cap runs into the
metaphysis or the tuberosity the rim is not the anatomical neck and that normal tilts towards
the humeral axis (docs/geometry.md: 4-25 deg on the demo's bones, 42 deg on the analytic test
bone), beyond what the fitted inclination can take up.

**The fit** (:func:`fit_cut`): at the postoperative fit's view and scale, each plane's model
outline (convex hull of the kept points projected) is a target and the contour's pose is refitted
from the best pose so far; the level is scanned over ``cut_level_range`` (head radii below the
centre) in ``cut_level_step`` steps at the estimated neck axis, then level and inclination are
polished together by Nelder-Mead (the inclination within ``cut_angle_range_deg``). The
postoperative fit then scans its views again against the model so cut, and the cut is refitted at
the new view if the view changed (:func:`rtsa.geometry.shoulder.measure_shoulder`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import ConvexHull

from rtsa.geometry.overlap import Fit, Moving, Target, nelder_mead
from rtsa.geometry.projection import axis_basis, view_angles

STATIC_MARGIN_MM = 1.0  # nodes this far below every plane of the family are never cut


def _rot(k: np.ndarray, deg: float) -> np.ndarray:
    """Rotation matrix about unit ``k`` by ``deg`` (Rodrigues)."""
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    t = np.radians(deg)
    return np.eye(3) + np.sin(t) * kx + (1 - np.cos(t)) * (kx @ kx)


def articular_patch(verts: np.ndarray, centre: np.ndarray, radius: float, tol_mm: float, *, normals=None,
                    normal_max_deg: float | None = None, edges=None, seeds=None) -> np.ndarray:
    """Nodes on the articular surface: within ``tol_mm`` of the sphere, with the normal within
    ``normal_max_deg`` of the radial direction (when normals are given), and - with the mesh edges
    - the connected patch of such nodes that holds most of the ``seeds`` (the nodes the sphere was
    fitted to; default: all of them)."""
    rel = np.asarray(verts, float) - centre
    dist = np.linalg.norm(rel, axis=1)
    art = np.abs(dist - radius) <= tol_mm
    if normals is not None and normal_max_deg is not None:
        nrm = np.asarray(normals, float)
        cos = np.einsum("ij,ij->i", nrm, rel) / np.maximum(np.linalg.norm(nrm, axis=1) * dist, 1e-12)
        art &= cos >= np.cos(np.radians(normal_max_deg))
    if edges is not None and art.sum() >= 3:
        e = np.asarray(edges)
        e = e[art[e[:, 0]] & art[e[:, 1]]]
        g = coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(len(rel), len(rel)))
        _, lab = connected_components(g, directed=False)
        seed = art if seeds is None else (art & seeds)
        if not seed.any():
            seed = art
        art &= lab == np.bincount(lab[seed]).argmax()
    return art


def neck_axis(verts: np.ndarray, edges: np.ndarray, centre: np.ndarray, patch: np.ndarray) -> np.ndarray:
    """The articular margin's axis (module doc): the normal of the least-squares plane through the
    patch's outer rim (its boundary nodes, the largest connected loop of them: holes in the patch
    have rims too), turned towards the patch."""
    verts = np.asarray(verts, float)
    e = np.asarray(edges)
    u = verts[patch] - centre
    towards = (u / np.linalg.norm(u, axis=1, keepdims=True)).mean(axis=0)
    rim = np.zeros(len(verts), bool)
    cross = patch[e[:, 0]] != patch[e[:, 1]]
    rim[e[cross].ravel()] = True
    rim &= patch
    if rim.sum() >= 3:
        re = e[rim[e[:, 0]] & rim[e[:, 1]]]
        g = coo_matrix((np.ones(len(re)), (re[:, 0], re[:, 1])), shape=(len(verts), len(verts)))
        _, lab = connected_components(g, directed=False)
        rim &= lab == np.bincount(lab[rim]).argmax()
    if rim.sum() < 3:
        return towards / np.linalg.norm(towards)
    p = verts[rim] - verts[rim].mean(axis=0)
    n = np.linalg.svd(p, full_matrices=False)[2][2]
    return n if n @ towards >= 0 else -n


def neck_at_angle(verts: np.ndarray, centre: np.ndarray, patch: np.ndarray, axis_direction: np.ndarray,
                  neck_shaft_deg: float) -> np.ndarray:
    """The family's axis at ``neck_shaft_deg`` from the distal humeral axis (``axis_direction``),
    turned about it towards the articular patch's mean direction from the centre (its version)."""
    a = np.asarray(axis_direction, float) / np.linalg.norm(axis_direction)
    u = np.asarray(verts, float)[patch] - centre
    towards = (u / np.linalg.norm(u, axis=1, keepdims=True)).mean(axis=0)
    m = towards - (towards @ a) * a
    if np.linalg.norm(m) < 1e-9:
        raise ValueError("the articular surface lies along the humeral axis: its version is undefined")
    m /= np.linalg.norm(m)
    t = np.radians(neck_shaft_deg)
    return np.cos(t) * a + np.sin(t) * m


@dataclass(frozen=True)
class Cut:
    """One plane of the family: ``level_mm`` below the centre along ``normal``, ``angle_deg`` its turn
    from the estimated neck axis."""

    level_mm: float
    angle_deg: float
    normal: np.ndarray

    def as_dict(self, family: "CutFamily") -> dict:
        a = family.axis
        return {"below_centre_mm": float(self.level_mm), "below_centre_radii": float(self.level_mm / family.radius),
                "angle_deg": float(self.angle_deg), "normal": [float(x) for x in self.normal],
                "neck_shaft_angle_deg": float(np.degrees(np.arccos(np.clip(self.normal @ a, -1.0, 1.0))))}


class CutFamily:
    """The model's nodes and edges, its head and axes, and the planes of the family (module doc).
    ``level_range`` (head radii below the centre) and ``angle_range`` (deg) bound the family; the
    nodes below every plane of it are kept by each (their 3D hull stands for them)."""

    def __init__(self, verts: np.ndarray, edges: np.ndarray, centre: np.ndarray, radius: float,
                 axis_direction: np.ndarray, neck: np.ndarray, level_range: tuple[float, float],
                 angle_range: tuple[float, float]):
        self.centre = np.asarray(centre, float)
        self.radius = float(radius)
        a = np.asarray(axis_direction, float)
        self.axis = a / np.linalg.norm(a)
        n0 = np.asarray(neck, float)
        self.neck = n0 / np.linalg.norm(n0)
        k = np.cross(self.axis, self.neck)
        if np.linalg.norm(k) < 1e-9:
            raise ValueError("the neck axis is parallel to the humeral axis: no family of neck cuts")
        self.k = k / np.linalg.norm(k)
        self.level_range = (float(level_range[0]) * self.radius, float(level_range[1]) * self.radius)
        self.angle_range = (float(angle_range[0]), float(angle_range[1]))
        self.e1, self.e2, self.e3 = axis_basis(self.axis)
        rel = np.asarray(verts, float) - self.centre
        # highest (v - c) . n(phi) over the angle range: A cos(phi) + B sin(phi)
        a_, b_ = rel @ self.neck, rel @ np.cross(self.k, self.neck)
        phis = np.radians(np.array(self.angle_range))
        top = np.max([a_ * np.cos(p) + b_ * np.sin(p) for p in phis], axis=0)
        stat = np.arctan2(b_, a_)
        inside = (stat >= phis[0]) & (stat <= phis[1])
        top = np.where(inside, np.hypot(a_, b_), top)
        static = top < -self.level_range[1] - STATIC_MARGIN_MM
        e = np.asarray(edges)
        live = ~(static[e[:, 0]] & static[e[:, 1]])
        self.edges = e[live]
        used = np.zeros(len(rel), bool)
        used[self.edges.ravel()] = True
        used |= ~static
        self.idx = np.flatnonzero(used)  # the nodes a plane can cut (and their edges' other ends)
        remap = np.full(len(rel), -1)
        remap[self.idx] = np.arange(len(self.idx))
        self.edges = remap[self.edges]
        self.rel = rel[self.idx]
        st = rel[static]
        self.static_hull = st[ConvexHull(st).vertices] if len(st) > 4 else st

    def cut(self, level_mm: float, angle_deg: float) -> Cut:
        return Cut(float(level_mm), float(angle_deg), _rot(self.k, angle_deg) @ self.neck)

    def middle(self) -> Cut:
        """The plane in the middle of the level range, normal to the estimated neck axis (the start)."""
        return self.cut(0.5 * (self.level_range[0] + self.level_range[1]), 0.0)

    def kept_points(self, cut: Cut) -> np.ndarray:
        """The nodes below the plane and the section's points, relative to the centre (module doc)."""
        keep, sec = self._split(self.rel @ cut.normal + cut.level_mm)
        return np.vstack([self.static_hull, self.rel[keep], sec])

    def _split(self, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The nodes kept by a plane (``h <= 0``, ``h`` the signed distance of each node beyond it)
        and the plane's section: the points where the mesh's edges cross it."""
        keep = h <= 0
        e = self.edges
        cross = keep[e[:, 0]] != keep[e[:, 1]]
        a, b = e[cross, 0], e[cross, 1]
        t = h[a] / (h[a] - h[b])
        return keep, self.rel[a] + t[:, None] * (self.rel[b] - self.rel[a])

    def project(self, pts_rel: np.ndarray, angle_deg: float) -> np.ndarray:
        """Points relative to the centre -> a view's model frame (:func:`rtsa.geometry.projection.project`)."""
        t = np.deg2rad(angle_deg)
        u = np.cos(t) * self.e1 + np.sin(t) * self.e2
        return np.column_stack([pts_rel @ u, pts_rel @ self.e3])

    def view_hull(self, cut: Cut, angle_deg: float) -> np.ndarray:
        """The outline (2D convex hull, the view's model frame) of the model so cut, at one view."""
        p = self.project(self.kept_points(cut), angle_deg)
        return p[ConvexHull(p).vertices]

    def view_hulls(self, cut: Cut, increment_deg: float, views=None) -> list[np.ndarray | None]:
        """:meth:`view_hull` at every view of the circle (through the 3D hull of the kept points);
        with ``views`` (indices) at those only (None elsewhere)."""
        pts = self.kept_points(cut)
        cand = pts[ConvexHull(pts).vertices]
        angles = view_angles(increment_deg)
        which = range(len(angles)) if views is None else set(int(v) for v in views)
        out: list = [None] * len(angles)
        for i in which:
            p = self.project(cand, angles[i])
            out[i] = p[ConvexHull(p).vertices]
        return out

    def untouched_from(self, n_angles: int = 9) -> float:
        """Axial distance from the centre (along the humeral axis, + distal) beyond which no plane of
        the family cuts the bone: the furthest section point of the deepest planes."""
        lo, hi = self.angle_range
        out = -np.inf
        for ang in np.linspace(lo, hi, n_angles):
            cut = self.cut(self.level_range[1], ang)
            h = self.rel @ cut.normal + cut.level_mm
            keep = h <= 0
            e = self.edges
            cross = keep[e[:, 0]] != keep[e[:, 1]]
            a, b = e[cross, 0], e[cross, 1]
            if len(a):
                t = h[a] / (h[a] - h[b])
                sec = self.rel[a] + t[:, None] * (self.rel[b] - self.rel[a])
                out = max(out, float((sec @ self.axis).max()))
        return out

    def beyond(self, y_mm: float) -> np.ndarray:
        """The model's points (relative to the centre) at least ``y_mm`` along the humeral axis from
        the centre: the nodes and the section of the transverse plane there."""
        keep, sec = self._split(y_mm - self.rel @ self.axis)
        return np.vstack([self.static_hull[self.static_hull @ self.axis >= y_mm], self.rel[keep], sec])

    def kept_nodes(self, verts: np.ndarray, cut: Cut) -> np.ndarray:
        """Boolean mask of ``verts`` (the model's nodes) below the plane."""
        return (np.asarray(verts, float) - self.centre) @ cut.normal + cut.level_mm <= 0


@dataclass
class CutFit:
    cut: Cut
    fit: Fit  # the contour's fit onto the model so cut, at the view
    n_fits: int
    levels: list  # (level mm, IoU) of the level scan

    def as_dict(self, family: CutFamily) -> dict:
        return {**self.cut.as_dict(family), "iou": float(self.fit.iou), "n_fits": int(self.n_fits),
                "level_scan": [[round(lv, 3), round(i, 5)] for lv, i in self.levels]}


COARSE = {"xatol": 0.1, "fatol": 1e-4, "maxiter": 60}  # the pose fits of the level scan (the pruned search's coarse pass)
LEVEL_SCAN = {"xatol": 0.1, "fatol": 1e-5, "maxiter": 100}  # scan_cut's pose fits along the levels
FINE = {"xatol": 0.05, "fatol": 1e-6}  # those of the polish


def fit_cut(contour: np.ndarray, family: CutFamily, view_angle_deg: float, scale: float, start, *,
            level_step: float, start_angle: float = 0.0) -> CutFit:
    """The plane of ``family`` whose model outline at ``view_angle_deg`` the contour (image mm,
    true size by ``scale``) overlaps best (module doc); the contour's pose is refitted for each
    plane from the best pose so far (``start``: (m_x, m_y, alpha)). ``level_step`` in head radii."""
    mv = Moving(contour)
    lo, hi = family.level_range
    a_lo, a_hi = family.angle_range
    best: dict = {"x": np.asarray(start, float), "cut": None, "fit": None}
    n = [0]

    def evaluate(level_mm: float, angle: float, options: dict) -> float:
        cut = family.cut(min(max(level_mm, lo), hi), min(max(angle, a_lo), a_hi))
        tg = Target(family.view_hull(cut, view_angle_deg))
        f = mv.fit(tg, scale, [best["x"]], **options)
        n[0] += 1
        if best["fit"] is None or f.iou > best["fit"].iou:
            best.update(cut=cut, fit=f, x=np.r_[f.pose.m, f.pose.alpha_deg])
        return f.iou

    step = level_step * family.radius
    levels = np.arange(lo, hi + 1e-9, step)
    scanned = [(float(lv), evaluate(lv, start_angle, COARSE)) for lv in levels]
    c0 = best["cut"]
    best["fit"] = None  # the polish's fits are finer: compare them among themselves
    evaluate(c0.level_mm, c0.angle_deg, FINE)
    simplex = np.array([[c0.level_mm, c0.angle_deg], [c0.level_mm + 0.5 * step, c0.angle_deg],
                        [c0.level_mm, c0.angle_deg + 4.0]])
    nelder_mead(lambda x: 1.0 - evaluate(x[0], x[1], FINE), simplex, xatol=0.1, fatol=1e-5, maxiter=40, maxfev=50)
    return CutFit(best["cut"], best["fit"], n[0], scanned)


@dataclass
class CutScan:
    """The postoperative fit with the cut: the view, the cut and the contour's fit onto the model so cut."""

    view_index: int
    cut_fit: CutFit
    n_fits: int
    per_view_iou: list  # best IoU per view of the level scan (NaN: not scanned over levels)


def scan_cut(contour: np.ndarray, family: CutFamily, angles_deg, scale: float, *, level_step: float,
             views=None, keep_views: int = 4, coarse_maxiter: int = 60) -> CutScan:
    """Views and cut levels searched together (module doc): (A) the views at three levels of the
    family (a quarter, half and three quarters down its range; every other view when the whole
    circle is searched), a coarse fit from the aligned start (both orientations at the middle
    level, the middle level's pose at the others); (B) the best view of each of the ``keep_views``
    best regions of views (:func:`_peaks`) over every level of the scan, warm-started along it from
    its best level of (A), then its neighbouring views at its best level and, where one of them is
    better, the level scan there; (C) the best ``POLISHED`` (view, level) pairs' level and
    inclination polished (:func:`_polish`), the best kept; (D) the neighbouring views at the
    polished cut, and a final restart. The fits that do not depend on each other go together
    (:meth:`rtsa.geometry.overlap.Moving.fit_many`), through the shoulder's fit cache
    (:func:`rtsa.geometry.fitting.shared_fits`)."""
    from rtsa.geometry.fitting import _Fitter

    mv = Moving(contour)
    angles = np.asarray(angles_deg, float)
    nv = len(angles)
    allowed = list(range(nv)) if views is None else sorted({int(v) % nv for v in views})
    allowed_set = set(allowed)
    lo, hi = family.level_range
    step = level_step * family.radius
    levels = np.arange(lo, hi + 1e-9, step)
    count = [0]
    hulls: dict = {}

    def target(level_mm: float, v: int) -> Target:
        key = (float(level_mm), int(v))
        if key not in hulls:
            hulls[key] = Target(family.view_hull(family.cut(level_mm, 0.0), angles[v]))
        return hulls[key]

    def fits(jobs):
        """[(target, starts, options)] -> their fits (batched, cached)."""
        fitter = _Fitter(mv, [t for t, _, _ in jobs])
        count[0] += len(jobs)
        return fitter.many([(k, scale, starts, kw) for k, (_, starts, kw) in enumerate(jobs)])

    # (A) views at three levels
    coarse_kw = {"xatol": 0.1, "fatol": 1e-4, "maxiter": coarse_maxiter}
    sub = allowed[::COARSE_VIEW_STEP] if len(allowed) == nv else allowed
    mid, upper, lower = (lo + (hi - lo) * q for q in (0.5, 0.25, 0.75))
    first = []
    for v in sub:
        tg = target(mid, v)
        s0 = mv.aligned_start(tg)
        first += [(tg, [s0], coarse_kw), (tg, [s0 + np.array([0.0, 0.0, 180.0])], coarse_kw)]
    out = fits(first)
    score, best_a = np.full(nv, -np.inf), {}
    for i, v in enumerate(sub):
        f = max(out[2 * i:2 * i + 2], key=lambda f: f.iou)
        score[v], best_a[v] = f.iou, (mid, np.r_[f.pose.m, f.pose.alpha_deg])
    x_mid = {v: best_a[v][1] for v in sub}
    for lv in (upper, lower):
        out = fits([(target(lv, v), [x_mid[v]], coarse_kw) for v in sub])
        for v, f in zip(sub, out):
            if f.iou > score[v]:
                score[v], best_a[v] = f.iou, (lv, np.r_[f.pose.m, f.pose.alpha_deg])
    cand = _peaks(score, sub, keep_views)
    # (B) level scans, batched across the candidates round by round
    per_view = np.full(nv, np.nan)

    def level_scans(starts: list[tuple[int, float, np.ndarray]]) -> list[tuple]:
        orders, done, tops = [], [{} for _ in starts], [None] * len(starts)
        reach = max(1, int(np.ceil(LEVEL_REACH * (len(levels) - 1))))
        for v, level_mm, _ in starts:
            j0 = int(np.argmin(np.abs(levels - level_mm)))
            orders.append([j0] + [j for k in range(1, reach + 1) for j in (j0 - k, j0 + k)])
        for r in range(len(orders[0]) if orders else 0):
            jobs, who = [], []
            for c, (v, _, x0) in enumerate(starts):
                j = orders[c][r]
                if not 0 <= j < len(levels):
                    continue
                nb = [done[c][i] for i in (j - 1, j + 1) if i in done[c]]
                jobs.append((target(levels[j], v), nb or [x0], LEVEL_SCAN))
                who.append(c)
            for c, f in zip(who, fits(jobs) if jobs else []):
                v, j = starts[c][0], orders[c][r]
                done[c][j] = np.r_[f.pose.m, f.pose.alpha_deg]
                if tops[c] is None or f.iou > tops[c][0]:
                    tops[c] = (f.iou, v, j, done[c][j])
        for t in tops:
            per_view[t[1]] = t[0] if not np.isfinite(per_view[t[1]]) else max(per_view[t[1]], t[0])
        return tops

    tops = level_scans([(v, best_a[v][0], best_a[v][1]) for v in cand])
    side_jobs, owners = [], []
    for c, (_, v, j, x) in enumerate(tops):
        for d in range(1, PEAK_SEPARATION):
            for u in ((v - d) % nv, (v + d) % nv):
                if u in allowed_set:
                    side_jobs.append((target(levels[j], u), [x], LEVEL_SCAN))
                    owners.append((c, u))
    again = []
    if side_jobs:
        better: dict[int, tuple] = {}
        for (c, u), f in zip(owners, fits(side_jobs)):
            if f.iou > tops[c][0] and (c not in better or f.iou > better[c][0]):
                better[c] = (f.iou, u, np.r_[f.pose.m, f.pose.alpha_deg])
        again_starts = [(u, levels[tops[c][2]], x) for c, (_, u, x) in sorted(better.items())]
        again = level_scans(again_starts) if again_starts else []
    tops = tops + again
    # (C) the best pairs polished
    polished = []
    chosen: list[tuple] = []
    for t in sorted(tops, key=lambda t: -t[0]):  # the best of POLISHED different regions of views
        if all(min((t[1] - u[1]) % nv, (u[1] - t[1]) % nv) >= PEAK_SEPARATION for u in chosen):
            chosen.append(t)
    for _, v, j, x in chosen[:POLISHED]:
        cf = _polish(mv, family, angles[v], scale, x, family.cut(levels[j], 0.0), step)
        count[0] += cf.n_fits
        polished.append((v, cf))
    vb, cf = max(polished, key=lambda p: p[1].fit.iou)
    # (D) the neighbouring views at the polished cut, then a final restart
    vb, cf, n = _neighbours(mv, family, angles, scale, vb, cf, allowed_set)
    count[0] += n
    return CutScan(int(vb), cf, count[0], [float(x) for x in per_view])


def refit_cut(contour: np.ndarray, family: CutFamily, angles_deg, scale: float, view_index: int, cut: Cut, start, *,
              level_step: float) -> CutScan:
    """A cut scan's result refined at another scale: level and inclination polished (:func:`_polish`)
    at the view, then the neighbouring views at the polished cut and a final restart."""
    mv = Moving(contour)
    angles = np.asarray(angles_deg, float)
    cf = _polish(mv, family, angles[view_index], scale, np.asarray(start, float), cut, level_step * family.radius)
    vb, cf, n = _neighbours(mv, family, angles, scale, view_index, cf, set(range(len(angles))))
    return CutScan(int(vb), cf, cf.n_fits + n, [float("nan")] * len(angles))


def _neighbours(mv: Moving, family: CutFamily, angles: np.ndarray, scale: float, vb: int, cf: CutFit, allowed: set):
    """(D) of :func:`scan_cut`: the neighbouring views at the polished cut, then a final restart.
    Returns (view, cut fit, fits made)."""
    from rtsa.geometry.fitting import _Fitter

    nv = len(angles)
    x = np.r_[cf.fit.pose.m, cf.fit.pose.alpha_deg]
    near = [v for v in ((vb - 1) % nv, (vb + 1) % nv) if v in allowed]
    tgs = [Target(family.view_hull(cf.cut, angles[v])) for v in near]
    out = _Fitter(mv, tgs).many([(k, scale, [x], {"xatol": 0.01}) for k in range(len(tgs))]) if tgs else []
    for v, f in zip(near, out):
        if f.iou > cf.fit.iou:
            vb, cf = v, CutFit(cf.cut, f, cf.n_fits, cf.levels)
    final = _Fitter(mv, [Target(family.view_hull(cf.cut, angles[vb]))]).many(
        [(0, scale, [np.r_[cf.fit.pose.m, cf.fit.pose.alpha_deg]], {"xatol": 0.01})])[0]
    if final.iou > cf.fit.iou:
        cf = CutFit(cf.cut, final, cf.n_fits, cf.levels)
    return vb, cf, len(near) + 1


LEVEL_REACH = 0.34  # (B) scans the levels within this share of the range of its start (A's three levels are a quarter apart)
POLISHED = 2  # (C) polishes the best this many candidates of (B) (the estimated neck axis can be off by 10 deg)
COARSE_VIEW_STEP = 4  # (A) over the whole circle: every fourth view (B then looks at the candidates' neighbours at the full step)
PEAK_SEPARATION = 3  # views kept after the coarse pass lie at least this many views apart


def _peaks(score: np.ndarray, allowed, k: int) -> list[int]:
    """Up to ``k`` of the ``allowed`` views with the highest scores, at least PEAK_SEPARATION views
    apart on the circle (the best of each region of good views, not one region's neighbours)."""
    nv = len(score)
    out: list[int] = []
    for v in sorted(allowed, key=lambda v: -score[v]):
        if all(min((v - u) % nv, (u - v) % nv) >= PEAK_SEPARATION for u in out):
            out.append(int(v))
        if len(out) == k:
            break
    return sorted(out)


def _polish(mv: Moving, family: CutFamily, view_angle: float, scale: float, x0, cut0: Cut, step_mm: float) -> CutFit:
    """Level and inclination at one view from ``cut0`` by a pattern search: each round tries the
    level +- its step and the inclination +- its step (the contour's pose refitted for each plane
    from the best pose so far), moves to the best, and halves the steps where nothing was better;
    the level's step starts at half ``step_mm``, the inclination's at POLISH_ANGLE_STEP_DEG, and
    the search ends below POLISH_LEVEL_TOL_MM / POLISH_ANGLE_TOL_DEG or after POLISH_ROUNDS."""
    lo, hi = family.level_range
    a_lo, a_hi = family.angle_range
    best: dict = {"x": np.asarray(x0, float), "cut": None, "fit": None}
    n = [0]

    def evaluate(level_mm: float, angle: float) -> float:
        cut = family.cut(min(max(level_mm, lo), hi), min(max(angle, a_lo), a_hi))
        tg = Target(family.view_hull(cut, view_angle))
        f = mv.fit(tg, scale, [best["x"]], **FINE)
        n[0] += 1
        if best["fit"] is None or f.iou > best["fit"].iou:
            best.update(cut=cut, fit=f, x=np.r_[f.pose.m, f.pose.alpha_deg])
            return True
        return False

    evaluate(cut0.level_mm, cut0.angle_deg)
    dl, da = 0.5 * step_mm, POLISH_ANGLE_STEP_DEG
    for _ in range(POLISH_ROUNDS):
        c = best["cut"]
        moved = False
        for lv, ang in ((c.level_mm + dl, c.angle_deg), (c.level_mm - dl, c.angle_deg),
                        (c.level_mm, c.angle_deg + da), (c.level_mm, c.angle_deg - da)):
            moved |= evaluate(lv, ang)
        if not moved:
            dl, da = dl / 2, da / 2
            if dl < POLISH_LEVEL_TOL_MM and da < POLISH_ANGLE_TOL_DEG:
                break
    return CutFit(best["cut"], best["fit"], n[0], [])


POLISH_ANGLE_STEP_DEG = 6.0
POLISH_LEVEL_TOL_MM = 0.3
POLISH_ANGLE_TOL_DEG = 1.0
POLISH_ROUNDS = 6
