"""Fitting one 2D outline onto another by maximising their overlap (thesis 4.2.7, 4.2.8).

Overlap measure: intersection over union (Jaccard index) of the two areas,
``IoU = |A n B| / |A u B|``. Unlike the bare intersection area, it cannot be won by
enlarging one shape: a scaled-up contour gains intersection but gains union as fast, so
the scan over magnifications has an interior optimum. IoU is 1 only for identical shapes.

The pose of the moving outline (points ``p``, area centroid ``c``) at scale ``s`` is
``q = s R(alpha) (p - c) + m``: ``m`` is where its centroid lands and ``alpha`` the in-plane
rotation. Nelder-Mead optimises ``(m_x, m_y, alpha)``; it starts from the aligned centroids
and principal axes (or a better warm start from a neighbouring fit), because from a poor
start it stops in a local optimum.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import shapely

from rtsa.errors import InputDataError


def polygon_moments(coords: np.ndarray) -> tuple[float, np.ndarray, float]:
    """(area, area centroid, angle of the major principal axis in deg in [-90, 90))."""
    p = np.asarray(coords, float)
    x, y = p[:, 0], p[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cr = x * yn - xn * y
    a = cr.sum() / 2.0
    if abs(a) < 1e-12:
        raise ValueError("polygon has zero area")
    cx = ((x + xn) * cr).sum() / (6 * a)
    cy = ((y + yn) * cr).sum() / (6 * a)
    # second moments about the centroid
    xs, ys, xns, yns = x - cx, y - cy, xn - cx, yn - cy
    crs = xs * yns - xns * ys
    ixx = ((ys**2 + ys * yns + yns**2) * crs).sum() / 12.0
    iyy = ((xs**2 + xs * xns + xns**2) * crs).sum() / 12.0
    ixy = ((xs * yns + 2 * xs * ys + 2 * xns * yns + xns * ys) * crs).sum() / 24.0
    if a < 0:
        ixx, iyy, ixy = -ixx, -iyy, -ixy
    # covariance of the area: [[iyy, ixy], [ixy, ixx]] (x spread is iyy)
    ang = 0.5 * np.degrees(np.arctan2(2 * ixy, iyy - ixx))
    ang = (ang + 90.0) % 180.0 - 90.0
    return abs(a), np.array([cx, cy]), float(ang)


def check_contour(points: np.ndarray, path, what: str, min_points: int) -> np.ndarray:
    """A closed outline usable as an area: at least ``min_points`` (config
    geometry.min_contour_points), not self-intersecting."""
    p = np.asarray(points, float)
    if p.ndim != 2 or p.shape[1] != 2 or len(p) < min_points:
        raise InputDataError(path, f"{what} contour has {len(p)} points, fewer than the {min_points} needed")
    if not np.all(np.isfinite(p)):
        raise InputDataError(path, f"{what} contour has non-finite coordinates")
    if np.allclose(p[0], p[-1]):
        p = p[:-1]
    ring = shapely.LinearRing(p)
    if not ring.is_simple:
        raise InputDataError(path, f"{what} contour is self-intersecting")
    if shapely.Polygon(p).area <= 0:
        raise InputDataError(path, f"{what} contour encloses no area")
    return p


_NO_HOLES = np.empty(0, dtype=object)
_NAN_ALLOW = np.intc(0)  # shapely.linearrings(handle_nan="allow"), its default
_area, _intersection = shapely.lib.area, shapely.lib.intersection


def _polygon(coords: np.ndarray):
    """``shapely.Polygon(coords)`` (the ring closed), made by shapely's C functions directly."""
    return shapely.lib.polygons(shapely.lib.linearrings(coords, _NAN_ALLOW), _NO_HOLES)


def _polygons(coords: np.ndarray):
    """:func:`_polygon` of each (n x 2) outline of ``coords`` (k x n x 2), by one call."""
    return shapely.lib.polygons(shapely.lib.linearrings(coords, _NAN_ALLOW), _NO_HOLES)


def _rot(alpha_deg: float) -> np.ndarray:
    a = np.deg2rad(alpha_deg)
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s], [s, c]])


@dataclass
class Pose:
    """``q = scale R(alpha) (p - centroid) + m`` maps the moving outline into the target frame."""

    scale: float
    alpha_deg: float
    m: np.ndarray
    centroid: np.ndarray

    def apply(self, p: np.ndarray) -> np.ndarray:
        return self.scale * (np.asarray(p, float) - self.centroid) @ _rot(self.alpha_deg).T + self.m

    def inverse(self, q: np.ndarray) -> np.ndarray:
        return (np.asarray(q, float) - self.m) @ _rot(self.alpha_deg) / self.scale + self.centroid

    def as_dict(self) -> dict:
        return {"scale": float(self.scale), "alpha_deg": float(self.alpha_deg),
                "m": [float(v) for v in self.m], "centroid": [float(v) for v in self.centroid]}


@dataclass
class Fit:
    pose: Pose
    iou: float
    converged: bool
    n_eval: int


@dataclass
class Target:
    """A fixed outline to fit onto, with what the start needs precomputed."""

    coords: np.ndarray
    mask: object = None  # a region (shapely) left out of both areas, fixed in this frame
    clip: object = None  # a region (shapely) holding the target: only the outline's part in it counts
    polygon: object = field(init=False)
    area: float = field(init=False)
    centroid: np.ndarray = field(init=False)
    angle_deg: float = field(init=False)

    def __post_init__(self):
        self.coords = np.asarray(self.coords, float)
        self.polygon = shapely.Polygon(self.coords)
        self.area, self.centroid, self.angle_deg = polygon_moments(self.coords)
        self.outside = None
        if self.mask is not None:
            self.outside = shapely.difference(self.polygon, self.mask)
            self.outside_area = float(self.outside.area)
            shapely.prepare(self.outside)
        if self.clip is not None and self.mask is not None:
            raise ValueError("a target has a mask or a clip region, not both")
        if self.clip is not None:
            shapely.prepare(self.clip)
        shapely.prepare(self.polygon)


class Moving:
    """The outline that is moved (radiograph contour), centred on its area centroid."""

    def __init__(self, coords: np.ndarray):
        self.coords = np.asarray(coords, float)
        self.area, self.centroid, self.angle_deg = polygon_moments(self.coords)
        self.centred = self.coords - self.centroid

    def aligned_start(self, target: Target) -> np.ndarray:
        """Centroids and principal axes aligned: (m_x, m_y, alpha)."""
        d = (target.angle_deg - self.angle_deg + 90.0) % 180.0 - 90.0
        return np.array([target.centroid[0], target.centroid[1], d])

    def iou(self, x: np.ndarray, scale: float, target: Target) -> float:
        # the optimisers' inner loop (tens of thousands of calls per shoulder): shapely's C
        # functions without their Python wrappers (shapely.Polygon(q), shapely.intersection,
        # shapely.area give the same polygon and the same numbers, tests/test_geometry_method_parts.py)
        q = scale * self.centred @ _rot(x[2]).T + x[:2]
        poly = _polygon(q)
        area = scale * scale * self.area
        inter = _area(_intersection(poly, target.polygon))
        if target.clip is not None:  # the outline's part in the clip region against the target (inside it)
            union = _area(_intersection(poly, target.clip)) + target.area - inter
        elif target.outside is None:
            union = area + target.area - inter
        else:  # target area inside the mask that the outline does not cover is not counted
            union = area + target.outside_area - _area(_intersection(poly, target.outside))
        return float(inter / union) if union > 0 else 0.0

    def objective(self, scale: float, target: Target):
        """``x -> 1 - IoU(x)`` at a fixed scale: :meth:`iou` with the scaled outline and its area
        computed once (the same expressions, so the same numbers)."""
        scaled = scale * self.centred
        area = scale * scale * self.area
        tpoly, tarea, outside = target.polygon, target.area, target.outside
        if target.clip is not None:
            clip = target.clip

            def f(x) -> float:
                poly = _polygon(scaled @ _rot(x[2]).T + x[:2])
                inter = _area(_intersection(poly, tpoly))
                union = _area(_intersection(poly, clip)) + tarea - inter
                return 1.0 - (float(inter / union) if union > 0 else 0.0)
        elif outside is None:
            def f(x) -> float:
                inter = _area(_intersection(_polygon(scaled @ _rot(x[2]).T + x[:2]), tpoly))
                union = area + tarea - inter
                return 1.0 - (float(inter / union) if union > 0 else 0.0)
        else:
            oarea = target.outside_area

            def f(x) -> float:
                poly = _polygon(scaled @ _rot(x[2]).T + x[:2])
                inter = _area(_intersection(poly, tpoly))
                union = area + oarea - _area(_intersection(poly, outside))
                return 1.0 - (float(inter / union) if union > 0 else 0.0)
        return f

    def fit(self, target: Target, scale: float, starts: list[np.ndarray], *, step_mm: float = 2.0,
            step_deg: float = 3.0, xatol: float = 0.02, fatol: float = 1e-6, maxiter: int = 400) -> Fit:
        """Nelder-Mead from the best of ``starts`` (judged by their IoU): :func:`nelder_mead`,
        which takes the steps of ``scipy.optimize.minimize(method="Nelder-Mead")`` with this
        initial simplex and these tolerances (tests/test_fast_fits_give_the_same_numbers.py)."""
        scores = [self.iou(s, scale, target) for s in starts]
        problem = self._problem(scores, starts, step_mm, step_deg, xatol, fatol, maxiter)
        return self._result(nelder_mead(self.objective(scale, target), problem[0], xatol=xatol, fatol=fatol,
                                        maxiter=maxiter, maxfev=2 * maxiter, f0=problem[5]), scale, len(starts))

    def fit_many(self, jobs: list[tuple]) -> list[Fit]:
        """``[self.fit(target, scale, starts, **options) for target, scale, starts, options in jobs]``,
        the same fits, with the IoUs of all of them computed together: the starts in one batch,
        then each round of their Nelder-Mead steps in one batch (:meth:`ious`)."""
        if len(jobs) <= 1:
            return [self.fit(t, s, st, **kw) for t, s, st, kw in jobs]
        who = [(k, s) for k, (_, _, starts, _) in enumerate(jobs) for s in starts]
        flat = self.ious([s for _, s in who], [jobs[k][1] for k, _ in who], [jobs[k][0] for k, _ in who])
        problems, i = [], 0
        for target, scale, starts, kw in jobs:
            o = {"step_mm": 2.0, "step_deg": 3.0, "xatol": 0.02, "fatol": 1e-6, "maxiter": 400, **kw}
            problems.append(self._problem(flat[i:i + len(starts)], starts, o["step_mm"], o["step_deg"], o["xatol"],
                                          o["fatol"], o["maxiter"]))
            i += len(starts)

        single: dict = {}

        def batch(ks, xs):
            if len(ks) == 1:  # the last one running: its own objective (the same numbers, less overhead)
                k = ks[0]
                if k not in single:
                    single[k] = self.objective(jobs[k][1], jobs[k][0])
                return [single[k](xs[0])]
            return [1.0 - v for v in self.ious(xs, [jobs[k][1] for k in ks], [jobs[k][0] for k in ks])]

        return [self._result(r, scale, len(starts))
                for r, (_, scale, starts, _) in zip(nelder_mead_many(batch, problems), jobs)]

    def ious(self, xs: list, scales: list, targets: list[Target]) -> list[float]:
        """``[self.iou(x, s, t) for x, s, t in zip(xs, scales, targets)]``: every pose placed at once
        (the same elementwise products, rotations and matrix products as :meth:`iou`, stacked), the
        polygons, intersections and areas made by one call of each of shapely's array functions (the
        same GEOS operation on each, so the same numbers; tests/test_fast_fits_give_the_same_numbers.py)."""
        q = self._placed(xs, scales)
        polys = _polygons(q)
        inter = _area(_intersection(polys, np.array([t.polygon for t in targets], dtype=object)))
        s = np.asarray(scales, float)
        area = s * s * self.area
        masked = [k for k, t in enumerate(targets) if t.outside is not None]
        clipped = [k for k, t in enumerate(targets) if t.clip is not None]
        if clipped:
            union = area + np.array([t.area for t in targets]) - inter
            part = _area(_intersection(polys[clipped], np.array([targets[k].clip for k in clipped], dtype=object)))
            union[clipped] = part + np.array([targets[k].area for k in clipped]) - inter[clipped]
            if masked:
                out = _area(_intersection(polys[masked], np.array([targets[k].outside for k in masked], dtype=object)))
                union[masked] = area[masked] + np.array([targets[k].outside_area for k in masked]) - out
        elif masked:
            union = area + np.array([t.area for t in targets])
            union -= inter
            out = _area(_intersection(polys[masked], np.array([targets[k].outside for k in masked], dtype=object)))
            union[masked] = area[masked] + np.array([targets[k].outside_area for k in masked]) - out
        else:
            union = area + np.array([t.area for t in targets]) - inter
        with np.errstate(divide="ignore", invalid="ignore"):
            iou = np.where(union > 0, inter / union, 0.0)
        return iou.tolist()

    def _placed(self, xs: list, scales: list) -> np.ndarray:
        """``np.array([scale * self.centred @ _rot(x[2]).T + x[:2] for x, scale in zip(xs, scales)])``
        computed as one stack: each pose's rotation from the same cos and sin of the same radians,
        each product the same matrix product (tests/test_fast_fits_give_the_same_numbers.py checks it bit for bit)."""
        x = np.array(xs, float)
        a = np.deg2rad(x[:, 2])
        c, s = np.cos(a), np.sin(a)
        rt = np.empty((len(x), 2, 2))  # _rot(alpha).T, stacked
        rt[:, 0, 0] = c
        rt[:, 0, 1] = s
        rt[:, 1, 0] = -s
        rt[:, 1, 1] = c
        return (np.asarray(scales, float)[:, None, None] * self.centred) @ rt + x[:, None, :2]

    @staticmethod
    def _problem(scores, starts, step_mm, step_deg, xatol, fatol, maxiter) -> tuple:
        best = int(np.argmax(scores))
        x0 = np.asarray(starts[best], float)
        simplex = np.array([x0, x0 + [step_mm, 0, 0], x0 + [0, step_mm, 0], x0 + [0, 0, step_deg]])
        # the objective at x0 is 1 - its score (the same expressions): not computed again
        return simplex, xatol, fatol, maxiter, 2 * maxiter, 1.0 - scores[best]

    def _result(self, res: tuple, scale: float, n_starts: int) -> Fit:
        x, fun, nfev, success = res
        pose = Pose(scale, float(x[2]), np.array(x[:2]), self.centroid.copy())
        return Fit(pose, float(1.0 - fun), bool(success), int(nfev) + n_starts)


class _MaxFev(Exception):
    pass


def _sorted(sim: list, fsim: list) -> tuple[list, list]:
    """``sim`` and ``fsim`` ordered by ``fsim`` as scipy orders them (``np.argsort``). Distinct
    values have one order, which Python's sort finds faster; with ties (or a NaN) the order is
    numpy's, whose sort need not keep ties in place."""
    ind = sorted(range(len(fsim)), key=fsim.__getitem__)
    if any(not (fsim[a] < fsim[b]) for a, b in zip(ind, ind[1:])):
        ind = np.array(fsim).argsort()
    return [sim[i] for i in ind], [fsim[i] for i in ind]


def _nelder_mead_steps(simplex, xatol: float, fatol: float, maxiter: int, maxfev: int, f0: float | None):
    """:func:`nelder_mead` as a generator: yields each point to evaluate, is sent its value, and
    returns (x, f(x), evaluations, success)."""
    rho, chi, psi, sigma = 1, 2, 0.5, 0.5
    sim = [[float(v) for v in row] for row in np.asarray(simplex, float)]
    n = len(sim[0])
    if len(sim) != n + 1:
        raise ValueError("simplex must have N + 1 vertices of N coordinates")
    fsim = [np.inf] * (n + 1)
    ncalls = 0
    try:
        for k in range(n + 1):
            if ncalls >= maxfev:
                raise _MaxFev
            ncalls += 1
            fsim[k] = float(f0) if k == 0 and f0 is not None else float((yield sim[k]))
    except _MaxFev:
        pass
    sim, fsim = _sorted(sim, fsim)
    sim, fsim = _sorted(sim, fsim)  # scipy sorts twice
    iterations = 1
    rng = range(n)
    while ncalls < maxfev and iterations < maxiter:
        try:
            s0, f0_ = sim[0], fsim[0]
            # max(|...|) <= tol, as all(|...| <= tol): the same answer (NaN included), sooner
            if (all(abs(sim[i][d] - s0[d]) <= xatol for i in range(1, n + 1) for d in rng)
                    and all(abs(f0_ - fsim[i]) <= fatol for i in range(1, n + 1))):
                break
            acc = list(sim[0])
            for i in range(1, n):
                acc = [a + b for a, b in zip(acc, sim[i])]
            xbar = [a / n for a in acc]
            worst = sim[-1]
            xr = [(1 + rho) * b - rho * w for b, w in zip(xbar, worst)]
            if ncalls >= maxfev:
                raise _MaxFev
            ncalls += 1
            fxr = float((yield xr))
            doshrink = 0
            if fxr < fsim[0]:
                xe = [(1 + rho * chi) * b - rho * chi * w for b, w in zip(xbar, worst)]
                if ncalls >= maxfev:
                    raise _MaxFev
                ncalls += 1
                fxe = float((yield xe))
                if fxe < fxr:
                    sim[-1], fsim[-1] = xe, fxe
                else:
                    sim[-1], fsim[-1] = xr, fxr
            elif fxr < fsim[-2]:
                sim[-1], fsim[-1] = xr, fxr
            else:
                if fxr < fsim[-1]:
                    xc = [(1 + psi * rho) * b - psi * rho * w for b, w in zip(xbar, worst)]
                    if ncalls >= maxfev:
                        raise _MaxFev
                    ncalls += 1
                    fxc = float((yield xc))
                    if fxc <= fxr:
                        sim[-1], fsim[-1] = xc, fxc
                    else:
                        doshrink = 1
                else:
                    xcc = [(1 - psi) * b + psi * w for b, w in zip(xbar, worst)]
                    if ncalls >= maxfev:
                        raise _MaxFev
                    ncalls += 1
                    fxcc = float((yield xcc))
                    if fxcc < fsim[-1]:
                        sim[-1], fsim[-1] = xcc, fxcc
                    else:
                        doshrink = 1
                if doshrink:
                    s0 = sim[0]
                    for j in range(1, n + 1):
                        sim[j] = [a + sigma * (b - a) for a, b in zip(s0, sim[j])]
                        if ncalls >= maxfev:
                            raise _MaxFev
                        ncalls += 1
                        fsim[j] = float((yield sim[j]))
            iterations += 1
        except _MaxFev:
            pass
        sim, fsim = _sorted(sim, fsim)
    success = not (ncalls >= maxfev or iterations >= maxiter)
    return sim[0], float(min(fsim)), ncalls, success


def nelder_mead(func, simplex, *, xatol: float, fatol: float, maxiter: int, maxfev: int, f0: float | None = None):
    """Minimise ``func`` from ``simplex`` ((N+1) x N) by Nelder-Mead: a line-by-line copy of
    ``scipy.optimize.minimize(func, simplex[0], method="Nelder-Mead", options={"initial_simplex":
    simplex, "xatol": xatol, "fatol": fatol, "maxiter": maxiter, "maxfev": maxfev})`` (scipy
    1.x ``_minimize_neldermead``, no bounds, not adaptive) on Python floats instead of small numpy
    arrays: the same points, in the same order, with the same arithmetic (elementwise IEEE
    operations, the centroid summed vertex by vertex as ``np.add.reduce`` does, ties ordered by
    ``np.argsort``), so the same result, without the per-step overhead of numpy on 3-vectors.
    ``func`` gets each point as a list of floats; ``f0``, when given, is ``func(simplex[0])``, known
    to the caller (counted as an evaluation, as scipy counts it). Returns (x, f(x), evaluations,
    success)."""
    steps = _nelder_mead_steps(simplex, xatol, fatol, maxiter, maxfev, f0)
    try:
        x = next(steps)
        while True:
            x = steps.send(func(x))
    except StopIteration as stop:
        return stop.value


def nelder_mead_many(batch_func, problems: list[tuple]) -> list[tuple]:
    """:func:`nelder_mead` of several problems at once: ``problems`` are (simplex, xatol, fatol,
    maxiter, maxfev, f0); every round, the next point of each unfinished problem is evaluated
    by one call ``batch_func(indices, points)`` (-> their values). Each problem takes the steps it
    takes alone, so the results are :func:`nelder_mead`'s."""
    runs = [_nelder_mead_steps(*p) for p in problems]
    out: list = [None] * len(runs)
    pending = {}
    for k, r in enumerate(runs):
        try:
            pending[k] = next(r)
        except StopIteration as stop:
            out[k] = stop.value
    while pending:
        ks = list(pending)
        vals = batch_func(ks, [pending[k] for k in ks])
        for k, v in zip(ks, vals):
            try:
                pending[k] = runs[k].send(v)
            except StopIteration as stop:
                out[k] = stop.value
                del pending[k]
    return out

