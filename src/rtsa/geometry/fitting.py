"""Fitting radiograph contours to the rotated model projections and to each other
(thesis 4.2.7, 4.2.8).

Humerus: for every view (rotation of the model about its axis) and every candidate
magnification M, the contour in image mm is scaled by 1 / (1 + M/100) (image -> true size)
and its 2D shift and in-plane rotation are optimised by Nelder-Mead for the best
intersection over union with the view's convex hull (see :mod:`rtsa.geometry.overlap`).
Every optimisation starts from the aligned area centroids and principal axes (both
orientations of the principal axis are tried), or from the converged pose of the
neighbouring magnification of the same view (warm start).

Search (``search``):

* ``"exhaustive"``: every view x every magnification, each from the aligned start;
* ``"pruned"`` (default): (A) every view at the middle magnification, both orientations, a
  short Nelder-Mead; (B) the ``keep_views`` best views and their neighbours, every
  magnification, warm-started along the magnification scan; (C) the best pair polished to
  tight tolerances. tests/test_geometry_method_parts.py and ``rtsa.geometry.pipeline.compare_search`` (rule
  geometry_search_check, results/geometry/search_check.tsv) show that
  it finds the same optimum as the exhaustive search.

A fit "converges" when Nelder-Mead reports success and the IoU reaches ``min_iou``.

Caches (the one cache of the method's fits, at two levels; both deterministic, keyed by the exact
bytes of the inputs, a repeat returns a copy, a block inside another of its kind uses the outer
block's cache; the results are those without them, tests/test_fast_fits_give_the_same_numbers.py):

* :func:`shared_fits` - single contour fits (``Moving.fit``), in force inside every
  ``measure_shoulder`` call; a caller may hold one block around several shoulders' fits (the
  cells of a sensitivity analysis);
* :func:`shared_scans` - whole humerus scans (:func:`scan_humerus`) and clavicle fits
  (:func:`fit_clavicle`), opened by a caller that repeats the method on the same inputs (the
  sensitivity analyses' cells, the virtual surgery's fit before its cut).
"""

from __future__ import annotations

import contextlib
import copy
import functools
import hashlib
from dataclasses import dataclass

import numpy as np

from rtsa.geometry.overlap import Fit, Moving, Pose, Target


@dataclass
class ScanResult:
    view_index: int
    angle_deg: float
    magnification_pct: float
    fit: Fit
    converged: bool
    n_fits: int
    per_view_iou: list  # best IoU found per view (NaN where not evaluated at full scan)

    def as_dict(self) -> dict:
        return {"view_index": int(self.view_index), "view_angle_deg": float(self.angle_deg),
                "magnification_pct": float(self.magnification_pct), "iou": float(self.fit.iou),
                "converged": bool(self.converged), "optimiser_converged": bool(self.fit.converged),
                "n_fits": int(self.n_fits), "pose": self.fit.pose.as_dict()}


_SHARED: list[dict] = []  # the cache of the shared_fits block in force


@contextlib.contextmanager
def shared_fits():
    """Within the block, a fit (:meth:`Moving.fit <rtsa.geometry.overlap.Moving.fit>`) of the same
    outline onto the same outline at the same scale from the same starts with the same options is
    run once, and a repeat gets a copy of its result. The fit is deterministic, so the results are
    the same as without the block (tests/test_speedups_give_the_same_numbers.py); the humerus scans of one
    shoulder repeat many fits (the postoperative scan over every view repeats the windowed one's
    views; the joint view choice repeats the preoperative scan's views near the postoperative
    view). The keys are the exact bytes of the inputs. A block inside another uses the outer
    block's cache."""
    if _SHARED:
        yield _SHARED[-1]
        return
    _SHARED.append({"fits": {}, "outlines": {}, "hits": 0, "misses": 0})
    try:
        yield _SHARED[-1]
    finally:
        _SHARED.pop()


_SCANS: list[dict] = []  # the stats and caches of the shared_scans block in force


@contextlib.contextmanager
def shared_scans(stats: dict | None = None):
    """Within the block, a humerus scan (:func:`scan_humerus`) or clavicle fit
    (:func:`fit_clavicle`) whose arguments are byte-identical to an earlier one's is not run
    again: the repeat gets a copy of the earlier result. ``stats`` (a dict, updated and yielded)
    counts ``hits`` and ``misses``. A block inside another uses the outer block's cache and
    stats. A call whose arguments cannot be keyed (an object other than arrays, numbers, strings,
    shapely geometries and sequences of them) is run as without the block."""
    if _SCANS:
        yield _SCANS[-1]["stats"]
        return
    stats = stats if stats is not None else {}
    stats.setdefault("hits", 0)
    stats.setdefault("misses", 0)
    _SCANS.append({"stats": stats, "results": {}})
    try:
        yield stats
    finally:
        _SCANS.pop()


def _digest(obj, h) -> None:
    if obj is None:
        h.update(b"None")
    elif isinstance(obj, np.ndarray):
        a = np.ascontiguousarray(obj)
        h.update(str((a.dtype.str, a.shape)).encode())
        h.update(a.tobytes())
    elif isinstance(obj, (list, tuple)):
        h.update(f"seq{len(obj)}".encode())
        for o in obj:
            _digest(o, h)
    elif hasattr(obj, "wkb"):  # shapely geometry
        h.update(obj.wkb)
    elif isinstance(obj, (int, float, str, bool, np.floating, np.integer)):
        h.update(repr(obj).encode())
    else:
        raise TypeError(f"cannot key {type(obj)}")


def _scan_key(name: str, args, kwargs) -> str:
    """The key of one call: the function's name, the positional arguments as float arrays (a
    list as a list of them), the keyword arguments by name."""
    h = hashlib.sha256(name.encode())
    _digest([np.asarray(a, float) if not isinstance(a, list) else [np.asarray(x, float) for x in a] for a in args], h)
    for k in sorted(kwargs):
        h.update(k.encode())
        _digest(kwargs[k], h)
    return h.hexdigest()


def _through_shared_scans(function):
    """``function`` through the :func:`shared_scans` cache when a block is in force."""

    @functools.wraps(function)
    def cached(*args, **kwargs):
        if not _SCANS:
            return function(*args, **kwargs)
        block = _SCANS[-1]
        try:
            key = _scan_key(function.__name__, args, kwargs)
        except TypeError:
            return function(*args, **kwargs)
        if key in block["results"]:
            block["stats"]["hits"] += 1
            return copy.deepcopy(block["results"][key])
        block["stats"]["misses"] += 1
        res = function(*args, **kwargs)
        block["results"][key] = copy.deepcopy(res)
        return res

    return cached


def _outline_id(cache: dict, coords: np.ndarray, mask=None, clip=None) -> int:
    """A small number for an outline (and mask or clip region) in ``cache`` (the bytes are kept once)."""
    b = np.ascontiguousarray(coords, float)
    key = (b.shape, b.tobytes(), None if mask is None else mask.wkb, None if clip is None else clip.wkb)
    return cache["outlines"].setdefault(key, len(cache["outlines"]))


class _Fitter:
    """``Moving.fit`` of one outline onto targets, through the :func:`shared_fits` cache when one
    is in force."""

    def __init__(self, mv: Moving, targets: list[Target]):
        self.mv, self.targets = mv, targets
        self.cache = _SHARED[-1] if _SHARED else None
        if self.cache is not None:
            self.mv_id = _outline_id(self.cache, mv.coords)
            self.tg_ids = [_outline_id(self.cache, t.coords, t.mask, t.clip) for t in targets]

    def __call__(self, v: int, scale: float, starts, **kw) -> Fit:
        return self.many([(v, scale, starts, kw)])[0]

    def many(self, jobs: list[tuple]) -> list[Fit]:
        """The fits ``(view, scale, starts, options)``, computed together (``Moving.fit_many``)."""
        out: list = [None] * len(jobs)
        todo, keys = [], []
        for k, (v, scale, starts, kw) in enumerate(jobs):
            key = None
            if self.cache is not None:
                key = (self.mv_id, self.tg_ids[v], float(scale),
                       tuple(np.asarray(x, float).tobytes() for x in starts), tuple(sorted(kw.items())))
                hit = self.cache["fits"].get(key)
                if hit is not None:
                    self.cache["hits"] += 1
                    out[k] = copy.deepcopy(hit)
                    continue
                self.cache["misses"] += 1
            todo.append(k)
            keys.append(key)
        fits = self.mv.fit_many([(self.targets[jobs[k][0]], *jobs[k][1:]) for k in todo])
        for k, key, fit in zip(todo, keys, fits):
            out[k] = fit
            if key is not None:
                self.cache["fits"][key] = fit
        return out


def _starts(mv: Moving, tg: Target) -> list[np.ndarray]:
    s = mv.aligned_start(tg)
    return [s, s + np.array([0.0, 0.0, 180.0])]


def magnification_values(lo: float, hi: float, step: float) -> np.ndarray:
    if hi < lo:
        raise ValueError(f"magnification range [{lo}, {hi}] is empty")
    if step <= 0 or hi == lo:
        return np.array([float(lo)])
    n = int(np.floor((hi - lo) / step + 1e-9))
    vals = lo + step * np.arange(n + 1)
    if hi - vals[-1] > 1e-9:
        vals = np.append(vals, hi)
    return vals


@_through_shared_scans
def scan_humerus(contour_mm: np.ndarray, hulls: list[np.ndarray], angles_deg, magnifications_pct,
                 *, search: str, keep_views: int, min_iou: float,
                 coarse_maxiter: int = 60, xatol: float = 0.01, mask=None, views=None, clip=None) -> ScanResult:
    """Best view, magnification and pose of one radiograph's humerus contour.

    ``mask`` (a shapely geometry in the model frame) is left out of both areas; the
    postoperative fit masks the projected head, which the resection removed. ``clip`` (a shapely
    geometry holding every hull): only the contour's part inside it is compared. ``views``
    (indices) restricts the scan to those views (default: all).
    """
    mv = Moving(contour_mm)
    targets = [Target(h, mask, clip) for h in hulls]
    fit_view = _Fitter(mv, targets)
    mags = np.asarray(magnifications_pct, float)
    scales = 1.0 / (1.0 + mags / 100.0)
    nv, nm = len(targets), len(mags)
    allowed = list(range(nv)) if views is None else sorted({int(v) % nv for v in views})
    best: tuple[float, int, int, Fit] | None = None
    per_view = np.full(nv, np.nan)
    n_fits = 0

    def consider(v, j, fit):
        nonlocal best
        if best is None or fit.iou > best[0]:
            best = (fit.iou, v, j, fit)
        if not np.isfinite(per_view[v]) or fit.iou > per_view[v]:
            per_view[v] = fit.iou

    # the fits of a stage that do not depend on each other are made together (_Fitter.many), then
    # taken in the order of the loops they replace (ties: the first found is kept)
    if search == "exhaustive":
        jobs = [(v, s, _starts(mv, targets[v]), {"xatol": xatol}) for v in allowed for s in scales]
        for (v, s, _, _), j, fit in zip(jobs, [j for _ in allowed for j in range(nm)], fit_view.many(jobs)):
            consider(v, j, fit)
            n_fits += 1
    elif search == "pruned":
        jm = nm // 2
        coarse = np.full(nv, -np.inf)
        coarse_x = [None] * nv
        coarse_kw = {"xatol": 0.1, "fatol": 1e-4, "maxiter": coarse_maxiter}
        jobs = [(v, scales[jm], [x0], coarse_kw) for v in allowed for x0 in _starts(mv, targets[v])]
        fits = fit_view.many(jobs)
        for i, v in enumerate(allowed):
            f = max(fits[2 * i:2 * i + 2], key=lambda f: f.iou)
            coarse[v] = f.iou
            coarse_x[v] = np.r_[f.pose.m, f.pose.alpha_deg]
            n_fits += 2
        top = np.argsort(-coarse)[:min(keep_views, len(allowed))]
        cand = sorted({int((v + d) % nv) for v in top for d in (-1, 0, 1)} & set(allowed))
        order = [jm] + [j for k in range(1, nm) for j in (jm - k, jm + k) if 0 <= j < nm]
        # each view's magnification scan is warm-started along itself: the views go together
        done: dict[int, dict[int, np.ndarray]] = {v: {} for v in cand}
        found: dict[tuple[int, int], Fit] = {}
        for j in order:
            jobs = []
            for v in cand:
                nb = [done[v][i] for i in (j - 1, j + 1) if i in done[v]]
                starts = nb if nb else ([coarse_x[v]] if coarse_x[v] is not None else _starts(mv, targets[v]))
                jobs.append((v, scales[j], starts, {"xatol": 0.05, "fatol": 1e-6}))
            for v, fit in zip(cand, fit_view.many(jobs)):
                done[v][j] = np.r_[fit.pose.m, fit.pose.alpha_deg]
                found[v, j] = fit
        for v in cand:
            for j in order:
                n_fits += 1
                consider(v, j, found[v, j])
        # polish the best, and its neighbours in view and magnification
        _, vb, jb, _ = best
        for v in {(vb - 1) % nv, vb, (vb + 1) % nv} & set(allowed):
            for j in {max(jb - 1, 0), jb, min(jb + 1, nm - 1)}:
                x0 = np.r_[best[3].pose.m, best[3].pose.alpha_deg]
                consider(v, j, fit_view(v, scales[j], [x0], xatol=xatol))
                n_fits += 1
    else:
        raise ValueError(f"search must be 'pruned' or 'exhaustive', got {search!r}")
    # final restart from the optimum (Nelder-Mead can stall on a simplex that collapsed)
    iou, vb, jb, fit = best
    x0 = np.r_[fit.pose.m, fit.pose.alpha_deg]
    again = fit_view(vb, scales[jb], [x0], xatol=xatol)
    if again.iou > fit.iou:
        fit = again
    return ScanResult(int(vb), float(angles_deg[vb]), float(mags[jb]), fit,
                      bool(fit.converged and fit.iou >= min_iou), n_fits, [float(x) for x in per_view])


@dataclass
class ClavicleResult:
    ratio: float  # postop image size -> preop image size (mutual magnification)
    fit: Fit
    converged: bool
    scores: list

    def as_dict(self) -> dict:
        return {"mutual_magnification": float(self.ratio), "iou": float(self.fit.iou),
                "converged": bool(self.converged), "optimiser_converged": bool(self.fit.converged),
                "pose": self.fit.pose.as_dict()}


@_through_shared_scans
def fit_clavicle(postop_mm: np.ndarray, preop_mm: np.ndarray, ratios, *, min_iou: float,
                 xatol: float = 0.01) -> ClavicleResult:
    """Postop clavicle onto the preop one: centroids aligned, then shift + rotation by
    Nelder-Mead at each mutual magnification (scale of the postop contour)."""
    mv, tg = Moving(postop_mm), Target(preop_mm)
    fit_one = _Fitter(mv, [tg])
    # centroids aligned, no rotation (the two radiographs show the trunk alike), and the
    # principal-axes alignment as a second start
    start0 = np.r_[tg.centroid, 0.0]
    best, scores, prev = None, [], None
    for r in np.asarray(ratios, float):
        starts = [start0, mv.aligned_start(tg)] + ([prev] if prev is not None else [])
        fit = fit_one(0, float(r), starts, xatol=xatol)
        prev = np.r_[fit.pose.m, fit.pose.alpha_deg]
        scores.append(float(fit.iou))
        if best is None or fit.iou > best[1].iou:
            best = (float(r), fit)
    r, fit = best
    return ClavicleResult(r, fit, bool(fit.converged and fit.iou >= min_iou), scores)


__all__ = ["ScanResult", "ClavicleResult", "scan_humerus", "fit_clavicle", "magnification_values", "Pose",
           "shared_fits", "shared_scans"]
