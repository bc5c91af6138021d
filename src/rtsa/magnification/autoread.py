"""Automatic reading of the implant's two long edges on the radiograph's pixels, on a whole film.

The humeral body of the implant is a metal cylinder of known diameter (``true_diameter_mm``) and
height (``body_height_mm``). On an AP radiograph (presentation pixels: bright = dense,
:func:`rtsa.io.dicom.presentation_pixels`) its projection is a dense band between two straight,
parallel edges, ``true_diameter_mm`` x (1 + M) apart for M in ``magnification_range_pct``, as long
as the body is high; whatever else is on the film (the stem and glenosphere, bone, the
collimation, markers, the skin line) is narrower, wider, shorter, curved or not denser inside.
The detector (:func:`read_edges`):

1. **Finds the body** on the film reduced by block means so that the narrowest body is
   ``search_width_px`` wide: for every orientation (``search_angle_step_deg``) the reduced film is
   resampled with the candidate axis vertical; the step of every column (the mean of 2 pixels on
   its right minus 2 on its left) gives, for every width of the range, the band response min(step
   at the left edge, minus the step at the right edge): both edges rise toward a denser interior.
   Its mean along the axis over 0.8 x the lowest body height (magnified) scores a centre, an
   orientation and a width; the ``candidates`` best, apart from one another, are measured.
2. **Sub-pixel edges** at full resolution: every ``profile_step_mm`` along each edge, over the
   longest body's height, a profile normal to it (5 pixels averaged along the edge, smoothed by
   ``smoothing_px``) gives the edge as the extremum of its derivative, refined by a parabola.
3. **Parallel-pair RANSAC** (``ransac_trials``, ``ransac_residual_px``): two points of one edge give
   the direction, one of the other its offset. The taper to the stem, the liner, a collimation edge
   or a marker crossing the body are outliers.
4. **Checks of a candidate**: each edge straight over at least ``min_edge_length_mm`` and at most the
   longest body (magnified) + 5 mm, without a gap over ``max_edge_gap_mm`` (the end of the body seen
   across, which the stem interrupts, is not its edge), edges parallel within
   ``max_edge_angle_deg``, their distance in the range, each edge's step at least ``min_contrast``
   noise SDs. The first candidate that passes is the body.
5. **Edge-profile model.** The steepest gradient of a projected cylinder lies inside its geometric
   edge (the path length grows as sqrt(u) from the edge, u the distance into the body; blurred):
   each edge's mean profile over its inliers is fitted by background + slope + a(1 - exp(-kappa
   sqrt(s - e))) blurred by a Gaussian of SD sigma (least squares), and the points move to ``e``.
   The model is the geometry of a cylinder, not of the demo's renderer: tests read films whose
   edges another model draws (tests/test_autoread_on_a_second_renderer.py). A blur sigma above
   ``max_edge_blur_mm`` (motion) is a refusal.
6. **Confidence** = inlier fraction on the common stretch x min(1, stretch / 2 ``min_edge_length_mm``)
   x (1 - (RMS / ``max_rms_px``)^2); RMS at most ``max_rms_px``; below ``min_confidence`` refused.

A refused image has a reason that says what was seen and what to do (read it manually, check the
spacing, repeat the film); it is left to the manual readers. The inlier edge points are written as
one more observer's annotation (``auto``), so the same measurement
(:mod:`rtsa.magnification.measure`), exclusions and agreement code read them. Counter 0
("lateral") is the edge on the side of the smaller offset along the candidate's normal; the
diameter does not depend on the naming.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import ndimage, special

from rtsa.errors import InputDataError
from rtsa.io import read_radiograph, read_radiograph_sheet
from rtsa.lines import angle_between_deg, fit_line
from rtsa.magnification.annotations import write_edge_annotation

SETTINGS = ("true_diameter_mm", "magnification_range_pct", "body_height_mm", "search_width_px",
            "search_angle_step_deg", "candidates", "profile_step_mm", "smoothing_px", "ransac_residual_px",
            "ransac_trials", "min_edge_length_mm", "max_edge_gap_mm", "max_edge_sagitta_px", "max_rms_px",
            "max_edge_angle_deg",
            "max_edge_blur_mm", "min_contrast", "min_confidence")
TUPLES = ("magnification_range_pct", "body_height_mm")
SEARCH_LENGTH = 0.8  # the search's band length: this x the lowest body height
STEP_PX = 2  # the search's edge step: 2 reduced pixels either side
MAX_SEARCH_PX = 400  # the reduced film is at most this large (a film with a wrong, small pixel spacing)
PEAKS_PER_WIDTH = 8  # the search keeps this many local maxima per orientation and width


@dataclass(frozen=True)
class AutoreadSettings:
    """The detector's settings (config ``magnification.autoread`` with ``true_diameter_mm`` and
    ``max_edge_angle_deg`` of ``magnification``; see :mod:`rtsa.magnification.autoread`)."""

    true_diameter_mm: float
    magnification_range_pct: tuple[float, float]
    body_height_mm: tuple[float, float]
    search_width_px: int
    search_angle_step_deg: float
    candidates: int
    profile_step_mm: float
    smoothing_px: float
    ransac_residual_px: float
    ransac_trials: int
    min_edge_length_mm: float
    max_edge_gap_mm: float
    max_edge_sagitta_px: float
    max_rms_px: float
    max_edge_angle_deg: float
    max_edge_blur_mm: float
    min_contrast: float
    min_confidence: float

    @classmethod
    def from_config(cls, magnification: Mapping) -> AutoreadSettings:
        a = magnification["autoread"]
        return cls(true_diameter_mm=float(magnification["true_diameter_mm"]),
                   max_edge_angle_deg=float(magnification["max_edge_angle_deg"]),
                   **{k: (tuple(float(v) for v in a[k]) if k in TUPLES else a[k])
                      for k in SETTINGS if k not in ("true_diameter_mm", "max_edge_angle_deg")})


@dataclass
class EdgeReading:
    """What the detector found on one image (pixel coordinates X = column, Y = row)."""

    status: str  # "read" | "refused"
    reason: str = ""
    confidence: float = 0.0
    lateral_px: np.ndarray = field(default_factory=lambda: np.empty((0, 2)))
    medial_px: np.ndarray = field(default_factory=lambda: np.empty((0, 2)))
    diameter_px: float = float("nan")
    edge_angle_deg: float = float("nan")
    rms_px: float = float("nan")
    stretch_mm: float = float("nan")
    inlier_fraction: float = float("nan")
    contrast: float = float("nan")  # the weaker edge's step in noise SDs
    edge_blur_mm: float = float("nan")  # the profile model's blur (the larger of the two edges)
    n_candidates: int = 0
    candidate: int = 0  # which candidate (1 = best scored) was read, 0: none
    stage: int = 0  # how far a refused candidate got: 1 edges, 2 shape (length, straightness, parallel, width), 3 interior, 4 blur, 5 contrast, 6 confidence
    profile_model: bool = False  # the edges were placed by the profile model (else steepest gradient)

    def summary(self) -> dict:
        return {"status": self.status, "confidence": self.confidence, "diameter_px": self.diameter_px,
                "edge_angle_deg": self.edge_angle_deg, "rms_px": self.rms_px, "stretch_mm": self.stretch_mm,
                "inlier_fraction": self.inlier_fraction, "contrast": self.contrast,
                "edge_blur_mm": self.edge_blur_mm, "n_lateral": len(self.lateral_px),
                "n_medial": len(self.medial_px), "n_candidates": self.n_candidates, "candidate": self.candidate,
                "profile_model": self.profile_model, "reason": self.reason}


COLUMNS = ["image_id", "status", "confidence", "diameter_px", "edge_angle_deg", "rms_px", "stretch_mm",
           "inlier_fraction", "contrast", "edge_blur_mm", "n_lateral", "n_medial", "n_candidates", "candidate",
           "profile_model", "seconds", "reason"]
MANUAL = "read it manually"


def _refused(reason: str, **kw) -> EdgeReading:
    return EdgeReading(status="refused", reason=reason, **kw)


# --------------------------------------------------------------------------------------
# 1. finding the body: a dense band between two parallel edges, of the body's width and height
# --------------------------------------------------------------------------------------


def _block_mean(img: np.ndarray, f: int) -> np.ndarray:
    """Block means of f x f pixels (the last partial blocks dropped)."""
    if f == 1:
        return img
    r, c = (img.shape[0] // f) * f, (img.shape[1] // f) * f
    return img[:r, :c].reshape(r // f, f, c // f, f).mean(axis=(1, 3))


@dataclass(frozen=True)
class Candidate:
    """A band found by the search, in full-resolution pixels."""

    score: float
    centre: np.ndarray  # (x, y)
    axis: np.ndarray  # unit vector along the band
    normal: np.ndarray  # unit vector across it, from edge a to edge b
    width_px: float


def _band_candidates(coarse: np.ndarray, f: int, widths: np.ndarray, length: int, step_deg: float,
                     n_best: int) -> list[Candidate]:
    """The search (module doc, step 1) on the reduced film ``coarse`` (block size ``f``):
    candidate bands of the integer ``widths`` and ``length`` (reduced pixels), best first, at
    least half a width apart (or 20 deg apart in orientation).

    For one orientation the film is resampled on a grid (rows v along the axis, columns u across
    it); with cumulative sums along u, a band whose edges are columns a and b = a + width scores
    min(step at a, -step at b, interior mean - the higher outer mean) (steps: the mean of 2 columns
    inside minus 2 outside), averaged over ``length`` rows."""
    h, w = coarse.shape
    cy, cx = (h - 1) / 2, (w - 1) / 2
    corners = np.array([[-cx, -cy], [cx, -cy], [-cx, cy], [cx, cy]])
    k = STEP_PX
    found = []
    for deg in np.arange(0.0, 180.0, step_deg):
        th = np.radians(deg)
        d = np.array([np.sin(th), np.cos(th)])  # axis (x, y)
        n = np.array([np.cos(th), -np.sin(th)])  # normal
        cu, cv = corners @ n, corners @ d
        u = np.arange(np.floor(cu.min()), np.ceil(cu.max()) + 1, dtype=np.float32)
        v = np.arange(np.floor(cv.min()), np.ceil(cv.max()) + 1, dtype=np.float32)
        xs = (cx + u[None, :] * n[0] + v[:, None] * d[0]).astype(np.float32)
        ys = (cy + u[None, :] * n[1] + v[:, None] * d[1]).astype(np.float32)
        r = ndimage.map_coordinates(coarse, [ys, xs], order=1, cval=np.nan)
        nan = ~np.isfinite(r)
        c = np.zeros((r.shape[0], r.shape[1] + 1), np.float32)
        np.cumsum(np.where(nan, 0.0, r), axis=1, out=c[:, 1:])
        cb = np.zeros(c.shape, np.int32)
        np.cumsum(nan, axis=1, out=cb[:, 1:])
        n_cols = r.shape[1]
        if len(v) < length or n_cols < widths[0] + 2 * k + 2:
            continue
        # per column j (k <= j < n_cols - k): the means of the k columns left and right of it
        left = (c[:, k:n_cols - k] - c[:, 0:n_cols - 2 * k]) / k
        right = (c[:, 2 * k + 1:n_cols + 1] - c[:, k + 1:n_cols - k + 1]) / k
        missing = (cb[:, 2 * k + 1:n_cols + 1] - cb[:, 0:n_cols - 2 * k]) > 0
        left[missing], right[missing] = np.nan, np.nan
        step = right - left
        m = step.shape[1]
        for wd in widths:
            if wd >= m:
                continue
            na = m - wd  # edges a = j and b = j + wd (indices into the per-column arrays)
            a0 = k  # column of the first a
            inner = (c[:, a0 + wd:a0 + wd + na] - c[:, a0 + 1:a0 + 1 + na]) / (wd - 1)
            inner_bad = (cb[:, a0 + wd:a0 + wd + na] - cb[:, a0 + 1:a0 + 1 + na]) > 0
            band = np.minimum(np.minimum(step[:, :na], -step[:, wd:]),
                              inner - np.maximum(left[:, :na], right[:, wd:]))
            band[np.isnan(band) | inner_bad] = -1e6  # off the film: no band (float64 sums keep the others exact)
            cs = np.zeros((band.shape[0] + 1, na), np.float64)
            np.cumsum(band, axis=0, out=cs[1:])
            score = ((cs[length:] - cs[:-length]) / length).astype(np.float32)
            # local maxima of this width (a band and the wider one of the bone around it are both kept)
            peaks = (score == ndimage.maximum_filter(score, size=(max(3, length // 2), 3))) & (score > 0)
            vi, ai = np.nonzero(peaks)
            if len(vi) > PEAKS_PER_WIDTH:
                top = np.argpartition(-score[vi, ai], PEAKS_PER_WIDTH)[:PEAKS_PER_WIDTH]
                vi, ai = vi[top], ai[top]
            for v_i, a_i in zip(vi, ai):
                uu = u[a0 + a_i] + wd / 2.0  # the band's centre across: edges at columns a and a + width
                vv = v[v_i] + (length - 1) / 2.0
                centre = np.array([cx + uu * n[0] + vv * d[0], cy + uu * n[1] + vv * d[1]])
                found.append((float(score[v_i, a_i]), centre, d, n, float(wd)))
    found.sort(key=lambda t: -t[0])
    out: list[Candidate] = []
    for score, centre, d, n, wd in found:
        full = centre * f + (f - 1) / 2  # reduced pixel i is the block of full pixels i f .. i f + f - 1
        if any(np.hypot(*(full - o.centre)) < 0.3 * wd * f and abs(d @ o.axis) > np.cos(np.radians(20))
               and abs(wd * f - o.width_px) < 0.08 * o.width_px for o in out):
            continue
        out.append(Candidate(score, full, d, n, wd * f))
        if len(out) >= n_best:
            break
    return out


# --------------------------------------------------------------------------------------
# 2. sub-pixel edge positions along profiles normal to the edges
# --------------------------------------------------------------------------------------


def _profiles(img, theta, rho, t_values, half_window, rising: bool, smoothing_px: float):
    """Sub-pixel edge positions (X, Y) and edge strengths along one coarse line."""
    n = np.array([np.cos(theta), np.sin(theta)])  # normal (x, y)
    d = np.array([-n[1], n[0]])  # direction along the edge
    step = 0.5
    s = np.arange(-half_window, half_window + step / 2, step)
    a = np.arange(-2.0, 2.01, 1.0)  # average over 5 pixels along the edge
    base = rho * n[None, :] + t_values[:, None] * d[None, :]  # (nt, 2)
    pts = base[:, None, None, :] + a[None, :, None, None] * d + s[None, None, :, None] * n
    vals = ndimage.map_coordinates(img, [pts[..., 1].ravel(), pts[..., 0].ravel()], order=1, mode="nearest")
    prof = vals.reshape(pts.shape[:3]).mean(axis=1)  # (nt, ns)
    prof = ndimage.gaussian_filter1d(prof, smoothing_px / step, axis=1)
    grad = np.gradient(prof, step, axis=1)
    if not rising:
        grad = -grad
    k = np.clip(np.argmax(grad[:, 1:-1], axis=1) + 1, 1, len(s) - 2)
    g0, g1, g2 = (grad[np.arange(len(k)), k + o] for o in (-1, 0, 1))
    den = g0 - 2 * g1 + g2
    frac = np.divide(0.5 * (g0 - g2), den, out=np.zeros_like(den), where=np.abs(den) > 1e-12)
    offset = s[k] + np.clip(frac, -1, 1) * step
    xy = base + offset[:, None] * n[None, :]
    return xy, g1, offset


# --------------------------------------------------------------------------------------
# 3. RANSAC of a parallel pair
# --------------------------------------------------------------------------------------


def _ransac_pair(pa, pb, threshold, trials, rng):
    """Inlier masks of the best parallel pair through points ``pa`` and ``pb`` (n x 2 each)."""
    best, best_n = (np.zeros(len(pa), bool), np.zeros(len(pb), bool)), -1
    for _ in range(trials):
        first_a = rng.random() < 0.5
        p, q = (pa, pb) if first_a else (pb, pa)
        i, j = rng.choice(len(p), 2, replace=False)
        d = p[j] - p[i]
        norm = np.hypot(*d)
        if norm < 1e-6:
            continue
        nrm = np.array([-d[1], d[0]]) / norm
        k = rng.integers(len(q))
        res_p = np.abs((p - p[i]) @ nrm)
        res_q = np.abs((q - q[k]) @ nrm)
        ip, iq = res_p < threshold, res_q < threshold
        count = int(ip.sum() + iq.sum())
        if count > best_n:
            best_n = count
            best = (ip, iq) if first_a else (iq, ip)
    return best


_GAUSS = (np.array([-np.sqrt(3 / 5), 0.0, np.sqrt(3 / 5)]), np.array([5 / 9, 8 / 9, 5 / 9]))  # 3-point Gauss-Legendre


def _cylinder(v, rho, kappa):
    """A cylinder's projected path at depth ``v`` (px) into it from its edge, relative to its
    largest (2 rho), through the saturating display 1 - exp(-kappa path) normalised to 1 at the
    centre (kappa -> 0: the path itself, linear)."""
    path = np.sqrt(np.clip(v * (2 * rho - v), 0.0, None)) / rho
    if kappa < 1e-6:
        return path
    return np.expm1(-kappa * path) / np.expm1(-kappa)


def _edge_model(s_grid, e, sigma, amp, kappa, c, m, rho, _blur=None):
    """A projected metal cylinder's edge seen at ``s`` (interior toward +s): background c + m s plus
    amp times its displayed path (:func:`_cylinder`: the path grows as sqrt(u) from the edge, u = s - e,
    and saturates in the display by kappa), blurred by a Gaussian of SD sigma; ``rho``: the
    cylinder's radius [px] (half the pair's distance).

    The path is averaged over each 0.2 px interval of a fine grid exactly enough (Gauss-Legendre in
    sqrt(u), which takes away the edge's square root), so the model is smooth in e. ``_blur``: a dict
    kept by the caller for one ``s_grid``: the normal CDF's weights, which depend on sigma only,
    computed once per sigma (the least-squares Jacobian varies one parameter at a time, so most
    evaluations share the sigma of another)."""
    fine = 0.2
    u = np.arange(s_grid[0] - 4.0 * 4 - 1, s_grid[-1] + 1, fine)
    lo, hi = np.clip(u[:-1] - e, 0.0, None), np.clip(u[1:] - e, 0.0, None)
    wl, wh = np.sqrt(lo), np.sqrt(hi)
    nodes, weights_gl = _GAUSS
    w = 0.5 * (wl + wh)[:, None] + 0.5 * (wh - wl)[:, None] * nodes[None, :]
    vals = _cylinder(w * w, rho, kappa) * 2 * w  # d(u) = 2 w dw
    integral = 0.5 * (wh - wl) * (vals * weights_gl[None, :]).sum(axis=1)
    h = integral / fine  # the interval means of the displayed path
    h = np.append(h, h[-1])  # beyond the window: the last value
    # Gaussian blur as a weighted sum: the integral of h against the normal density
    weights = None if _blur is None else _blur.get(float(sigma))
    if weights is None:
        uu = np.append(u, s_grid[-1] + 100.0)
        cdf = special.ndtr((uu[None, :] - s_grid[:, None]) / sigma)
        weights = (cdf[:, 0], cdf[:, 1:] - cdf[:, :-1])
        if _blur is not None:
            if len(_blur) >= 16:
                _blur.clear()
            _blur[float(sigma)] = weights
    cdf0, dcdf = weights
    blurred = h[0] * cdf0 + (dcdf * h[None, :]).sum(axis=1)
    return c + m * s_grid + amp * blurred


def _profile_offset(img, line, points, inward: np.ndarray, rho: float, window=(-12.0, 16.0)) -> tuple[float, float] | None:
    """Offset (px, along ``inward``) of the edge of the model fit (:func:`_edge_model`, radius
    ``rho``) to the mean profile normal to ``line`` over its inlier ``points``, from the line, and
    the model's blur SD (px); None when the fit fails."""
    from scipy.optimize import least_squares

    s_grid = np.arange(window[0], window[1] + 0.25, 0.5)
    pts = points[:, None, :] + s_grid[None, :, None] * inward[None, None, :]
    vals = ndimage.map_coordinates(img, [pts[..., 1].ravel(), pts[..., 0].ravel()], order=1, mode="nearest")
    prof = np.median(vals.reshape(pts.shape[:2]), axis=0)  # robust to a structure crossing part of the edge
    lo, hi = np.median(prof[s_grid < 0.5 * window[0]]), np.median(prof[s_grid > 0.75 * window[1]])
    top = _cylinder(np.array([window[1]]), rho, 0.0)[0]
    x0 = [0.0, 1.0, (hi - lo) / max(top, 1e-3), 0.0, lo, 0.0]  # the display's saturation as log(kappa)

    def residual(q):
        return _edge_model(s_grid, q[0], q[1], q[2], float(np.exp(q[3])), q[4], q[5], rho, _blur=blur) - prof

    try:
        blur = {}
        fit = least_squares(residual, x0, x_scale=[1, 1, abs(x0[2]) + 1, 1, abs(lo) + 1, 1],
                            bounds=([-4, 0.2, 0, -6.0, -np.inf, -np.inf], [4, 12, np.inf, 7.0, np.inf, np.inf]),
                            max_nfev=150)
    except (ValueError, np.linalg.LinAlgError):
        return None
    if not fit.success or abs(fit.x[0]) > 3.5:
        return None
    return float(fit.x[0]), float(fit.x[1])


def _stretch(points: np.ndarray) -> float:
    """Length of a set of (nearly collinear) points along their line."""
    if len(points) < 2:
        return 0.0
    line = fit_line(points)
    t = (points - line.point) @ line.direction
    return float(t.max() - t.min())


def _edge_step(img, points, inward) -> float:
    """One edge's step in noise SDs: the median just inside (3-12 px) minus just outside, over the
    noise just outside (the SD of the differences between neighbouring profiles, robust, / sqrt 2)."""
    offsets = np.arange(3.0, 12.5, 1.0)
    ins = points[None, :, :] + offsets[:, None, None] * inward[None, None, :]
    outs = points[None, :, :] - offsets[:, None, None] * inward[None, None, :]
    vi = ndimage.map_coordinates(img, [ins[..., 1].ravel(), ins[..., 0].ravel()], order=1, mode="nearest")
    vo = ndimage.map_coordinates(img, [outs[..., 1].ravel(), outs[..., 0].ravel()], order=1, mode="nearest")
    vo = vo.reshape(len(offsets), len(points))
    order = np.argsort((points - points.mean(axis=0)) @ np.array([-inward[1], inward[0]]))
    diff = np.diff(vo[:, order], axis=1)
    noise = 1.4826 * np.median(np.abs(diff - np.median(diff))) / np.sqrt(2) + 1e-6
    return float((np.median(vi) - np.median(vo)) / noise)


def _sagitta(points: np.ndarray) -> float:
    """How far a parabola through the points bows from their straight line over their stretch [px]."""
    line = fit_line(points)
    t = (points - line.point) @ line.direction
    dist = (points - line.point) @ line.normal
    c2 = np.polyfit(t, dist, 2)[0]
    return float(abs(c2) * (0.5 * (t.max() - t.min())) ** 2)


def _along_line(img, line, inward, t_half, step_px, rising, s: AutoreadSettings, strong):
    """Pass 2 (module doc, step 2): the edge points within ``ransac_residual_px`` of ``line`` over
    +-``t_half`` px from its point, profiles normal to it searching +-3 px; returns the points and
    their position along the line."""
    n_line = inward if rising else -inward  # the profile's +s direction: rising along it
    theta = float(np.arctan2(n_line[1], n_line[0]))
    d_line = np.array([-np.sin(theta), np.cos(theta)])
    rho = float(line.point @ n_line)
    t0 = float(line.point @ d_line)
    t_values = t0 + np.arange(-t_half, t_half + step_px / 2, step_px)
    xy, g, off = _profiles(img, theta, rho, t_values, 3.0, rising, s.smoothing_px)
    ok = (np.abs(off) < s.ransac_residual_px) & (g > strong)
    ok &= (xy[:, 0] >= 0) & (xy[:, 0] <= img.shape[1] - 1) & (xy[:, 1] >= 0) & (xy[:, 1] <= img.shape[0] - 1)
    return xy[ok], t_values[ok] - t0


def _run(t: np.ndarray, centre: float, max_gap: float) -> np.ndarray:
    """Mask of the contiguous run of sorted-able positions ``t`` (gaps <= ``max_gap``) nearest to ``centre``."""
    if len(t) == 0:
        return np.zeros(0, bool)
    order = np.argsort(t)
    ts = t[order]
    breaks = np.flatnonzero(np.diff(ts) > max_gap)
    starts, ends = np.r_[0, breaks + 1], np.r_[breaks, len(ts) - 1]
    dist = [0.0 if ts[a] <= centre <= ts[b] else min(abs(ts[a] - centre), abs(ts[b] - centre))
            for a, b in zip(starts, ends)]
    k = int(np.argmin(dist))
    mask = np.zeros(len(t), bool)
    mask[order[starts[k]:ends[k] + 1]] = True
    return mask


def _interior_band(img, line_a, line_b, ts, inward_a, spacing_mm: float, groups: int = 6) -> float:
    """The share of the pair's length with a denser band between its edges: profiles across the
    pair at positions ``ts`` along edge a, averaged in ``groups`` stretches along the edges (the
    noise averages out, a structure along them does not); a stretch has a band when its strongest
    gradient 2 mm or more inside either edge is over half the weaker edge's own. Around the body,
    the bone's cortices are such a pair over the body's whole length; the body's own interior has
    no band but where the liner's seat or a bone crossing it lies."""
    width = float(line_b.distance(line_a.point[None, :])[0])
    sgrid = np.arange(-0.1 * width, 1.1 * width + 0.25, 0.5)
    base = line_a.point[None, :] + ts[:, None] * line_a.direction[None, :]
    pts = base[:, None, :] + sgrid[None, :, None] * inward_a[None, None, :]
    vals = ndimage.map_coordinates(img, [pts[..., 1].ravel(), pts[..., 0].ravel()], order=1, mode="nearest")
    prof = vals.reshape(pts.shape[:2])
    margin = 2.0 / spacing_mm
    inner = (sgrid > margin) & (sgrid < width - margin)
    near_a, near_b = np.abs(sgrid) < margin, np.abs(sgrid - width) < margin
    bands = []
    for g in np.array_split(prof, min(groups, len(prof))):
        grad = np.abs(np.gradient(ndimage.gaussian_filter1d(g.mean(axis=0), 0.5 / spacing_mm / 0.5), 0.5))
        bands.append(grad[inner].max() > 0.5 * min(grad[near_a].max(), grad[near_b].max()))
    return float(np.mean(bands))


def _continuation(img, lat, med, line_a, line_b, inward_a, spacing_mm: float) -> float:
    """How dense the band's continuation beyond its ends is: along the pair's middle, 3-20 mm beyond
    each end of the edges' common stretch (the median over a strip of a fifth of the width), above
    the level 8-15 mm outside the edges, relative to the interior's (30-70 % of the way across)
    above that level; the larger of the two ends. The body continues into the stem below it and
    the liner and glenosphere above; the body's ends seen across (its sides beyond them) have bone
    and soft tissue beyond."""
    width = float(line_b.distance(line_a.point[None, :])[0])
    d = line_a.direction
    ta, tb = (lat - line_a.point) @ d, (med - line_a.point) @ d
    t_lo, t_hi = max(ta.min(), tb.min()), min(ta.max(), tb.max())
    if t_hi <= t_lo:
        return 0.0

    def sample(t, s_across):
        p = line_a.point[None, None, :] + t[:, None, None] * d[None, None, :] + s_across[None, :, None] * inward_a
        return ndimage.map_coordinates(img, [p[..., 1].ravel(), p[..., 0].ravel()], order=1, mode="nearest")

    beyond = np.arange(3.0, 20.01, 1.0) / spacing_mm
    strip = width * np.linspace(0.4, 0.6, 5)
    inside = np.median(sample(np.linspace(t_lo, t_hi, 20), width * np.linspace(0.3, 0.7, 9)))
    out = np.arange(8.0, 15.01, 1.0) / spacing_mm
    outside = np.median(np.concatenate([sample(np.linspace(t_lo, t_hi, 20), -out),
                                        sample(np.linspace(t_lo, t_hi, 20), width + out)]))
    ends = [np.median(sample(t_lo - beyond, strip)), np.median(sample(t_hi + beyond, strip))]
    return float((max(ends) - outside) / max(inside - outside, 1e-9))


def _parallel_and_wide(angle: float, diameter: float, width_px, s: AutoreadSettings) -> str:
    """Why a pair of edge lines is not the implant's body (not parallel enough, or not the implant's
    width), or "" when it may be; checked on the search's lines and again on the refined ones."""
    if angle > s.max_edge_angle_deg:
        return f"edges {angle:.1f} deg from parallel (at most {s.max_edge_angle_deg:g} deg); {MANUAL}"
    if not width_px[0] <= diameter <= width_px[1]:
        return (f"edge distance {diameter:.0f} px outside the implant's {width_px[0]:.0f}-{width_px[1]:.0f} px: "
                f"check the file's pixel spacing; {MANUAL}")
    return ""


def _measure(img, cand: Candidate, spacing_mm: float, s: AutoreadSettings, width_px, rng):
    """Measure one candidate at full resolution (module doc, steps 2-5): the reading, or the
    refusal with its reason; ``stage`` says how far the candidate got."""
    n = cand.normal
    theta = float(np.arctan2(n[1], n[0]))
    rho_c = float(cand.centre @ n)
    rho_a, rho_b = rho_c - cand.width_px / 2, rho_c + cand.width_px / 2
    t_c = float(cand.centre @ np.array([-np.sin(theta), np.cos(theta)]))
    lo_pct, hi_pct = s.magnification_range_pct
    max_len_px = (s.body_height_mm[1] * (1 + hi_pct / 100) + 5.0) / spacing_mm
    search_px = SEARCH_LENGTH * s.body_height_mm[0] * (1 + lo_pct / 100) / spacing_mm
    step_px = s.profile_step_mm / spacing_mm
    # pass 1: over the search's band, profiles searching a few mm either side of its edges
    t_values = t_c + np.arange(-search_px / 2, search_px / 2 + step_px / 2, step_px)
    half_window = max(0.12 * cand.width_px, 12.0)
    pa, ga, _ = _profiles(img, theta, rho_a, t_values, half_window, True, s.smoothing_px)
    pb, gb, _ = _profiles(img, theta, rho_b, t_values, half_window, False, s.smoothing_px)
    inside = lambda p: (p[:, 0] >= 0) & (p[:, 0] <= img.shape[1] - 1) & (p[:, 1] >= 0) & (p[:, 1] <= img.shape[0] - 1)  # noqa: E731
    strong = 0.35 * np.median(np.concatenate([ga, gb]))
    keep_a, keep_b = inside(pa) & (ga > strong), inside(pb) & (gb > strong)
    if keep_a.sum() < 3 or keep_b.sum() < 3:
        return _refused(f"too few profiles with a clear edge on the best pair of edges; {MANUAL}", stage=1)
    ia, ib = _ransac_pair(pa[keep_a], pb[keep_b], s.ransac_residual_px, s.ransac_trials, rng)
    if ia.sum() < 3 or ib.sum() < 3:
        return _refused(f"no parallel pair of straight edges among the edge points; {MANUAL}", stage=1)
    line_a, line_b = fit_line(pa[keep_a][ia]), fit_line(pb[keep_b][ib])
    inward_a = line_a.normal if line_a.normal @ n > 0 else -line_a.normal
    inward_b = line_b.normal if line_b.normal @ n < 0 else -line_b.normal
    # pass 2: along each line over the longest body, the contiguous straight stretch
    strong2 = 0.3 * np.median(np.concatenate([ga[keep_a][ia], gb[keep_b][ib]]))
    gap_px = s.max_edge_gap_mm / spacing_mm
    edges = []
    for line, inward, rising in ((line_a, inward_a, True), (line_b, inward_b, False)):
        pts, t = _along_line(img, line, inward, 0.5 * max_len_px + 4 * step_px, step_px, rising, s, strong2)
        keep = _run(t, 0.0, gap_px)
        edges.append(pts[keep])
    lat, med = edges
    if len(lat) < 3 or len(med) < 3:
        return _refused(f"no straight stretch along the edges found by the search; {MANUAL}", stage=1)
    stretch_mm = min(_stretch(lat), _stretch(med)) * spacing_mm
    line_a, line_b = fit_line(lat), fit_line(med)
    angle = angle_between_deg(line_a, line_b)
    diameter = float(np.concatenate([line_b.distance(lat), line_a.distance(med)]).mean())
    kw = {"stretch_mm": stretch_mm, "edge_angle_deg": angle, "diameter_px": diameter}
    if stretch_mm < s.min_edge_length_mm:
        return _refused(f"straight edges over {stretch_mm:.1f} mm only (at least {s.min_edge_length_mm:g} mm): the "
                        f"body is cut by the film's border or the collimation, or covered; {MANUAL}", stage=2, **kw)
    if stretch_mm > max_len_px * spacing_mm:
        return _refused(f"straight parallel edges over {stretch_mm:.0f} mm, longer than a humeral body "
                        f"({max_len_px * spacing_mm:.0f} mm at most): not the implant's body; {MANUAL}", stage=2, **kw)
    why = _parallel_and_wide(angle, diameter, width_px, s)
    if why:
        return _refused(why, stage=2, **kw)
    sagitta = max(_sagitta(lat), _sagitta(med))
    if sagitta > s.max_edge_sagitta_px:
        return _refused(f"curved edges (bowing {sagitta:.1f} px over their stretch; at most {s.max_edge_sagitta_px:g} px): "
                        f"not the body's straight edges; {MANUAL}", stage=2, **kw)
    inward_a = line_a.normal if line_a.normal @ n > 0 else -line_a.normal
    inward_b = line_b.normal if line_b.normal @ n < 0 else -line_b.normal
    ta = (lat - line_a.point) @ line_a.direction
    band = _interior_band(img, line_a, line_b, np.arange(ta.min(), ta.max(), step_px), inward_a, spacing_mm)
    if band >= 0.5:
        return _refused(f"a denser band lies between the edges over {band:.0%} of their length: not the body's "
                        f"edges (the bone around it?); {MANUAL}", stage=3, **kw)
    cont = _continuation(img, lat, med, line_a, line_b, inward_a, spacing_mm)
    if cont < 0.5:
        return _refused(f"neither end of the pair continues into a dense band ({cont:.0%} of the interior; the body "
                        f"continues into the stem and the liner): the body's ends seen across, not its sides; {MANUAL}",
                        stage=3, **kw)
    # the steepest gradient of a blurred cylinder edge lies inside its geometric edge: move each
    # edge's points to the edge of the profile model fitted to its mean profile
    model_fit, blur = True, []
    for name, line, inward in (("a", line_a, inward_a), ("b", line_b, inward_b)):
        pts = lat if name == "a" else med
        fit = _profile_offset(img, line, pts, inward, 0.5 * diameter)
        if fit is None:
            model_fit = False
            continue
        off, sigma = fit
        blur.append(sigma * spacing_mm)
        if name == "a":
            lat = lat + off * inward
        else:
            med = med + off * inward
    kw["edge_blur_mm"] = max(blur) if blur else float("nan")
    if blur and max(blur) > s.max_edge_blur_mm:
        return _refused(f"edges blurred over {max(blur):.2f} mm (SD; at most {s.max_edge_blur_mm:g} mm): the patient "
                        f"moved or the film is unsharp; {MANUAL} or repeat the film", stage=4, **kw)
    contrast = min(_edge_step(img, lat, inward_a), _edge_step(img, med, inward_b))
    kw["contrast"] = contrast
    if contrast < s.min_contrast:
        return _refused(f"the body's edges stand out by {contrast:.1f} noise SDs only (at least {s.min_contrast:g}): "
                        f"low dose, or dense bone over the implant; {MANUAL}", stage=5, **kw)
    line_a, line_b = fit_line(lat), fit_line(med)
    angle = angle_between_deg(line_a, line_b)
    rms = float(np.sqrt(np.mean(np.concatenate([line_a.distance(lat), line_b.distance(med)]) ** 2)))
    diameter = float(np.concatenate([line_b.distance(lat), line_a.distance(med)]).mean())
    # inlier fraction over the profiles of the common stretch of both edges
    ta, tb = (lat - line_a.point) @ line_a.direction, (med - line_a.point) @ line_a.direction
    common_lo, common_hi = max(ta.min(), tb.min()), min(ta.max(), tb.max())
    common = max(common_hi - common_lo, 0.0)
    n_expected = 2 * (common / step_px + 1)
    n_in = int(((ta >= common_lo) & (ta <= common_hi)).sum() + ((tb >= common_lo) & (tb <= common_hi)).sum())
    inlier_fraction = float(min(1.0, n_in / n_expected)) if common > 0 else 0.0
    kw.update(lateral_px=lat, medial_px=med, diameter_px=diameter, edge_angle_deg=angle, rms_px=rms,
              inlier_fraction=inlier_fraction, profile_model=model_fit)
    confidence = inlier_fraction * min(1.0, stretch_mm / (2 * s.min_edge_length_mm)) * max(0.0, 1 - (rms / s.max_rms_px) ** 2)
    kw["confidence"] = float(confidence)
    if rms > s.max_rms_px:
        return _refused(f"edge points {rms:.2f} px RMS from the lines (at most {s.max_rms_px:g} px); {MANUAL}",
                        stage=6, **kw)
    why = _parallel_and_wide(angle, diameter, width_px, s)
    if why:
        return _refused(why, stage=6, **kw)
    if confidence < s.min_confidence:
        return _refused(f"confidence {confidence:.2f} below {s.min_confidence:g}; {MANUAL}", stage=6, **kw)
    return EdgeReading(status="read", **kw)


def read_edges(pixels: np.ndarray, spacing_mm: float, settings: AutoreadSettings, seed: int = 0) -> EdgeReading:
    """Find the implant body's two long edges on one radiograph (see the module's doc)."""
    s = settings
    img = np.asarray(pixels, dtype=np.float32)
    if img.ndim != 2 or min(img.shape) < 32:
        return _refused(f"not a 2D image of at least 32 x 32 pixels (shape {img.shape})")
    lo_pct, hi_pct = s.magnification_range_pct
    width_px = (s.true_diameter_mm * (1 + lo_pct / 100) / spacing_mm, s.true_diameter_mm * (1 + hi_pct / 100) / spacing_mm)
    f = max(1, int(width_px[0] // s.search_width_px), int(np.ceil(max(img.shape) / MAX_SEARCH_PX)))
    coarse = _block_mean(img, f).astype(np.float32)
    w_lo, w_hi = int(np.floor(width_px[0] / f)), int(np.ceil(width_px[1] / f))
    widths = np.arange(w_lo, w_hi + 1, 2 if w_hi - w_lo > 5 else 1)  # the steps' 2 px tolerate a width 1 px off
    length = max(3, int(SEARCH_LENGTH * s.body_height_mm[0] * (1 + lo_pct / 100) / spacing_mm / f))
    what = (f"no humeral body found: no band of two straight parallel edges {s.true_diameter_mm:g} mm x (1 + M) apart "
            f"(M {lo_pct:g} to {hi_pct:g} %: {width_px[0]:.0f}-{width_px[1]:.0f} px at {spacing_mm:g} mm per pixel) "
            f"with a denser interior over {SEARCH_LENGTH * s.body_height_mm[0]:.0f} mm")
    if min(coarse.shape) <= widths[0] + 2 * STEP_PX + 2:
        return _refused(f"{what}: the image is narrower than the body; check the file's pixel spacing; {MANUAL}")
    cands = _band_candidates(coarse, f, widths, length, s.search_angle_step_deg, s.candidates)
    if not cands:
        return _refused(f"{what}; is the implant on the film, and is its pixel spacing right? {MANUAL}")
    rng = np.random.default_rng(seed)
    furthest = None
    for k, cand in enumerate(cands):
        res = _measure(img, cand, spacing_mm, s, width_px, rng)
        res.n_candidates, res.candidate = len(cands), k + 1
        if res.status == "read":
            return res
        if furthest is None or res.stage > furthest.stage:
            furthest = res
    furthest.candidate = 0
    if furthest.stage < 4:  # no candidate had the body's shape: say what the best one lacked
        first = cands[0]
        furthest.reason = (f"{what}; is the implant on the film, and is its pixel spacing right? {MANUAL} (the best "
                           f"pair of edges, {first.width_px * spacing_mm:.0f} mm apart at ({first.centre[0]:.0f}, "
                           f"{first.centre[1]:.0f}) px: {furthest.reason.split('; ' + MANUAL)[0]})")
    return furthest


# --------------------------------------------------------------------------------------
# The study: every image of the sheet -> auto annotations + a table of the detector's results
# --------------------------------------------------------------------------------------


def autoread_study(sheet_path, images_dir, out_dir, settings: AutoreadSettings, *, observer: str, spacing_tag: str,
                   spacing_fallback: bool, device_correction: float) -> pd.DataFrame:
    """Read every image of the sheet not flagged in it; write ``<out_dir>/<image_id>/<observer>.csv``
    for each image read and return one row per image (:data:`COLUMNS`: image_id, status,
    confidence, ..., seconds, reason). An image that cannot be read or has no spacing is
    ``refused`` with that reason."""
    sheet = read_radiograph_sheet(sheet_path)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    rows = []
    for k, row in enumerate(sheet.itertuples(index=False)):
        if row.exclude:
            continue
        t0 = time.perf_counter()
        try:
            rg = read_radiograph(Path(images_dir) / row.file, spacing_tag=spacing_tag, fallback=spacing_fallback,
                                 device_correction=device_correction, with_pixels=True)
        except InputDataError as exc:
            rows.append({"image_id": row.image_id, **_refused(str(exc)).summary(),
                         "seconds": time.perf_counter() - t0})
            continue
        sp = rg.spacing_mm
        if abs(sp[0] - sp[1]) > 1e-3 * sp[0]:
            res = _refused(f"non-square pixels {sp[0]} x {sp[1]} mm; {MANUAL}")
        else:
            res = read_edges(rg.pixels, float(sp[0]), settings, seed=k)
        if res.status == "read":
            write_edge_annotation(out_dir / row.image_id / f"{observer}.csv", res.lateral_px, res.medial_px)
        rows.append({"image_id": row.image_id, **res.summary(), "seconds": time.perf_counter() - t0})
    return pd.DataFrame(rows, columns=COLUMNS)
