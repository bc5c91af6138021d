"""Sphere fit to the humeral head and the longitudinal axis of the humerus (thesis 4.2.5).

The sphere is fitted by linear least squares, eqs. (2)-(7): for points (x, y, z),
``x^2 + y^2 + z^2 = 2 x x0 + 2 y y0 + 2 z z0 + (r^2 - x0^2 - y0^2 - z0^2)`` is linear in
``c = (x0, y0, z0, r^2 - |x0|^2)``; ``c`` is the least-squares solution of ``f = A c``.

Which nodes are fitted (config ``geometry.sphere_method``, docs/geometry.md):

* ``band`` (the thesis): every node within ``head_band_mm`` of the top of the head. On a real
  humerus the greater tuberosity rises to within a few mm of the apex, so the band holds
  non-articular bone and the sphere comes out too large and shifted towards the tuberosity.
* ``trimmed`` (default): the band is the starting set, and the sphere is fitted in two
  stages. (1) Least trimmed squares: the sphere is refitted to the ``sphere_keep_fraction``
  of the band nodes nearest it until that set repeats; the fit is not pulled by non-articular
  nodes as long as they are fewer than 1 - keep_fraction of the band (a plain least-squares
  start with outlier thresholds is: a tuberosity that fills a third of the band inflates the
  residual scale so much that no node is ever an outlier). (2) Every band node whose
  distance from the sphere is within ``sphere_trim_k`` robust SDs of the inliers' residuals
  (1.4826 x their median absolute deviation, at least ``sphere_trim_floor_mm``) and whose
  surface normal lies within ``sphere_normal_max_deg`` of the radial direction is an inlier;
  the sphere is refitted to them until the set repeats (at most ``sphere_max_iterations``
  fits per stage). Every band node is tested against the current sphere in each pass, so
  nodes may come back; the band still bounds the fitted area (the sphere-area sensitivity,
  Tab. 6, varies it).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np


@dataclass(frozen=True)
class Sphere:
    centre: np.ndarray  # (3,) mm
    radius: float  # mm
    rms_residual: float  # RMS of |p - centre| - radius over the fitted points, mm
    n_points: int
    inlier_tol_mm: float | None = None  # trimmed method: the final inlier threshold |residual| <= this, mm


def fit_sphere(points: np.ndarray) -> Sphere:
    """Linear least-squares sphere through ``points`` (n x 3, n >= 4, not coplanar)."""
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3 or len(p) < 4:
        raise ValueError("a sphere fit needs at least 4 points in 3D")
    # Centre the data for conditioning; the fit is translation-equivariant.
    shift = p.mean(axis=0)
    q = p - shift
    f = (q**2).sum(axis=1)  # eq. (5)
    a = np.column_stack([2 * q, np.ones(len(q))])  # eq. (6)
    c, *_ = np.linalg.lstsq(a, f, rcond=None)  # eq. (4), c as eq. (7)
    if np.linalg.matrix_rank(a) < 4:
        raise ValueError("points are degenerate (coplanar or collinear): no unique sphere")
    centre = c[:3]
    r2 = c[3] + centre @ centre
    if r2 <= 0:
        raise ValueError("sphere fit gave a non-positive squared radius")
    radius = float(np.sqrt(r2))
    resid = np.linalg.norm(q - centre, axis=1) - radius
    return Sphere(centre + shift, radius, float(np.sqrt(np.mean(resid**2))), len(p))


@dataclass(frozen=True)
class SphereMethod:
    """How the articular nodes are chosen (config ``geometry``: sphere_method,
    sphere_keep_fraction, sphere_trim_k, sphere_trim_floor_mm, sphere_normal_max_deg,
    sphere_max_iterations; module doc)."""

    method: str  # "band" | "trimmed"
    keep_fraction: float  # first stage: least trimmed squares over this fraction of the band
    trim_k: float  # second stage: outlier beyond this many robust SDs
    trim_floor_mm: float  # a residual below this is never an outlier [mm]
    normal_max_deg: float | None  # None: normals not used
    max_iterations: int


MIN_ARTICULAR_NODES = 10


def _trimmed_sphere(cand: np.ndarray, m: SphereMethod, unit_n: np.ndarray | None) -> tuple[Sphere, np.ndarray]:
    """The two stages of the ``trimmed`` method on the band nodes ``cand`` (module doc)."""
    # stage 1: least trimmed squares (concentration steps): refit to the keep_fraction of the
    # band nearest the current sphere until that set repeats; tolerates up to 1 - keep_fraction
    # of non-articular nodes in the band, however far they lie
    h = max(MIN_ARTICULAR_NODES, int(np.ceil(m.keep_fraction * len(cand))))
    sphere = fit_sphere(cand)
    inl = np.ones(len(cand), bool)
    for _ in range(int(m.max_iterations)):
        res = np.abs(np.linalg.norm(cand - sphere.centre, axis=1) - sphere.radius)
        new = np.zeros(len(cand), bool)
        new[np.argsort(res, kind="stable")[:h]] = True
        if np.array_equal(new, inl):
            break
        inl = new
        sphere = fit_sphere(cand[inl])
    # stage 2: every band node within trim_k robust SDs (of the inliers' residuals) of the
    # sphere and with a normal near the radial direction; refit until the set repeats
    cos_max = None if unit_n is None else np.cos(np.radians(m.normal_max_deg))
    tol = float("nan")
    for _ in range(int(m.max_iterations)):
        rel = cand - sphere.centre
        dist = np.linalg.norm(rel, axis=1)
        resid = dist - sphere.radius
        r_in = resid[inl]
        sd = 1.4826 * float(np.median(np.abs(r_in - np.median(r_in))))
        tol = max(m.trim_k * sd, m.trim_floor_mm)
        new = np.abs(resid) <= tol
        if cos_max is not None:
            new &= np.einsum("ij,ij->i", unit_n, rel) >= cos_max * dist
        if new.sum() < MIN_ARTICULAR_NODES:
            raise ValueError(f"the trimmed sphere fit kept {int(new.sum())} of {len(cand)} head-band nodes "
                             f"(at least {MIN_ARTICULAR_NODES} needed): no articular surface found")
        if np.array_equal(new, inl):
            break
        inl = new
        sphere = fit_sphere(cand[inl])
    return replace(sphere, inlier_tol_mm=float(tol)), inl


def articular_fit(vertices: np.ndarray, band_mm: float, method: SphereMethod,
                  normals: np.ndarray | None = None,
                  up: np.ndarray = np.array([0.0, 0.0, 1.0])) -> tuple[Sphere, np.ndarray]:
    """The head sphere and the boolean mask (over ``vertices``) of the nodes it was fitted to."""
    v = np.asarray(vertices, dtype=float)
    h = v @ up
    band = h >= h.max() - band_mm
    if method.method == "band":
        return fit_sphere(v[band]), band
    if method.method != "trimmed":
        raise ValueError(f"sphere_method must be 'band' or 'trimmed', got {method.method!r}")
    idx = np.flatnonzero(band)
    unit_n = None
    if normals is not None and method.normal_max_deg is not None:
        nrm = np.asarray(normals, dtype=float)[idx]
        unit_n = nrm / np.maximum(np.linalg.norm(nrm, axis=1, keepdims=True), 1e-12)
    sphere, inl = _trimmed_sphere(v[idx], method, unit_n)
    mask = np.zeros(len(v), bool)
    mask[idx[inl]] = True
    return sphere, mask


def distal_point(vertices: np.ndarray, band_mm: tuple[float, float],
                 up: np.ndarray = np.array([0.0, 0.0, 1.0])) -> np.ndarray:
    """Mean of the vertices between ``band_mm`` (from, to; config geometry.distal_band_mm) above
    the distal end of the model."""
    v = np.asarray(vertices, dtype=float)
    h = v @ up
    lo, hi = h.min() + band_mm[0], h.min() + band_mm[1]
    sel = v[(h >= lo) & (h <= hi)]
    if len(sel) < 3:
        raise ValueError(f"fewer than 3 mesh nodes {band_mm[0]}-{band_mm[1]} mm from the distal end")
    return sel.mean(axis=0)


@dataclass(frozen=True)
class HumerusAxis:
    sphere: Sphere
    distal: np.ndarray  # (3,) mm, mean of the distal band
    direction: np.ndarray  # (3,) unit vector, head centre -> distal point
    articular: np.ndarray | None = None  # boolean mask over the vertices: the nodes the sphere was fitted to

    @property
    def length(self) -> float:
        return float(np.linalg.norm(self.distal - self.sphere.centre))


def humerus_axis(vertices: np.ndarray, head_band_mm: float, distal_band_mm: tuple[float, float],
                 up: np.ndarray = np.array([0.0, 0.0, 1.0]), *, method: SphereMethod,
                 normals: np.ndarray | None = None) -> HumerusAxis:
    """Sphere fit to the articular nodes (``method``, starting from the head band of
    ``head_band_mm``; config geometry.head_band_mm and the sphere_* keys) and the longitudinal
    axis from its centre to the distal point (:func:`distal_point`)."""
    sphere, art = articular_fit(vertices, head_band_mm, method, normals, up)
    distal = distal_point(vertices, distal_band_mm, up)
    d = distal - sphere.centre
    n = np.linalg.norm(d)
    if n < 1e-6:
        raise ValueError("head centre and distal point coincide: no axis")
    return HumerusAxis(sphere, distal, d / n, art)
