"""The geometry stage's faster fits give the numbers of the code they replace, exactly: the
Nelder-Mead of rtsa.geometry.overlap against scipy.optimize.minimize, Moving.fit against the fit
written with scipy, and the two levels of the fit cache (shared_fits, shared_scans) against the
scans without them.
Oracle: _reference_fit and _reference_scan are frozen copies of the code before the speed-ups, kept only to compare with."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from conftest import cheap_settings, load_config, synthetic_case, synthetic_mesh
from scipy.optimize import minimize

from rtsa.geometry import overlap
from rtsa.geometry import shoulder as shoulder_mod
from rtsa.geometry.fitting import ScanResult, _starts, fit_clavicle, scan_humerus, shared_fits, shared_scans
from rtsa.geometry.overlap import Fit

_G = load_config()["geometry"]
MIN_IOU = {"humerus": _G["min_iou_humerus"], "clavicle": _G["min_iou_clavicle"]}


def _scipy_nm(func, simplex, **opts):
    res = minimize(lambda x: func(list(x)), simplex[0], method="Nelder-Mead",
                   options={"initial_simplex": simplex, **opts})
    return list(res.x), float(res.fun), int(res.nfev), bool(res.success)


def _blob(rng, n=40, a=30.0, b=50.0, noise=1.0):
    t = np.sort(rng.uniform(0, 2 * np.pi, n))
    p = np.c_[a * np.cos(t), b * np.sin(t)] + rng.normal(0, noise, (n, 2))
    return np.asarray(shapely.MultiPoint(p).convex_hull.exterior.coords)[:-1]


def _problems():
    """(objective, simplex, options): IoU objectives of random outlines (masked, far from the
    target: flat at 1, converging, stopped by maxiter / maxfev) and smooth / flat functions."""
    rng = np.random.default_rng(11)
    out = []
    for k in range(24):
        mv = overlap.Moving(_blob(rng, a=rng.uniform(20, 35), b=rng.uniform(35, 60)))
        mask = shapely.Point(0.0, 0.0).buffer(10.0) if k % 4 == 3 else None
        tg = overlap.Target(_blob(rng), mask)
        x0 = np.r_[rng.normal(0, 6, 2), rng.uniform(-30, 30)]
        if k % 6 == 5:
            x0[:2] += 400.0  # no overlap anywhere near: every vertex ties at 1
        simplex = np.array([x0, x0 + [2.0, 0, 0], x0 + [0, 2.0, 0], x0 + [0, 0, 3.0]])
        maxiter = [400, 60, 8][k % 3]
        opts = {"xatol": [0.01, 0.1, 0.05][k % 3], "fatol": [1e-6, 1e-4][k % 2], "maxiter": maxiter,
                "maxfev": 2 * maxiter if k % 5 else 7}
        out.append((mv.objective(rng.uniform(0.8, 1.1), tg), simplex, opts))
    quad = lambda x: (x[0] - 1.0) ** 2 + 3 * (x[1] + 2.0) ** 2 + 0.5 * x[2] ** 2  # noqa: E731
    flat = lambda x: 1.0 if x[0] > 0.3 else 0.5  # noqa: E731  (plateaus: ties)
    for f in (quad, flat):
        out.append((f, np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]),
                    {"xatol": 1e-8, "fatol": 1e-10, "maxiter": 500, "maxfev": 1000}))
    return out


@pytest.mark.parametrize("k", range(26))
def test_nelder_mead_takes_scipys_steps(k):
    func, simplex, opts = _problems()[k]
    got = overlap.nelder_mead(func, simplex, **opts)
    ref = _scipy_nm(func, simplex, **opts)
    assert got[0] == ref[0] and got[1:] == ref[1:]  # exactly: the same point, value, count, status
    # the known first value changes nothing but the work
    assert overlap.nelder_mead(func, simplex, **opts, f0=func(list(simplex[0]))) == got


def test_the_problems_reach_every_way_out():
    """The cases above converge, stop at maxiter and stop at maxfev (so all three paths are compared)."""
    ends = set()
    for func, simplex, opts in _problems():
        _, _, nfev, ok = overlap.nelder_mead(func, simplex, **opts)
        ends.add("ok" if ok else ("maxfev" if nfev >= opts["maxfev"] else "maxiter"))
    assert ends == {"ok", "maxfev", "maxiter"}


def _reference_fit(mv, target, scale, starts, *, step_mm=2.0, step_deg=3.0, xatol=0.02, fatol=1e-6, maxiter=400):
    """Moving.fit as it was written before, with scipy's Nelder-Mead."""
    scores = [mv.iou(s, scale, target) for s in starts]
    x0 = np.asarray(starts[int(np.argmax(scores))], float)
    simplex = np.array([x0, x0 + [step_mm, 0, 0], x0 + [0, step_mm, 0], x0 + [0, 0, step_deg]])
    res = minimize(lambda x: 1.0 - mv.iou(x, scale, target), x0, method="Nelder-Mead",
                   options={"initial_simplex": simplex, "xatol": xatol, "fatol": fatol,
                            "maxiter": maxiter, "maxfev": 2 * maxiter})
    return overlap.Fit(overlap.Pose(scale, float(res.x[2]), np.array(res.x[:2]), mv.centroid.copy()),
                       float(1.0 - res.fun), bool(res.success), int(res.nfev) + len(starts))


@pytest.mark.parametrize("masked", [False, True])
def test_moving_fit_is_the_scipy_fit(masked):
    rng = np.random.default_rng(5)
    mask = shapely.Point(0.0, 0.0).buffer(12.0) if masked else None
    for _ in range(6):
        mv, tg = overlap.Moving(_blob(rng, a=28, b=52)), overlap.Target(_blob(rng), mask)
        starts = [mv.aligned_start(tg), mv.aligned_start(tg) + [0, 0, 180.0], rng.normal(0, 3, 3)]
        for kw in ({}, {"xatol": 0.1, "fatol": 1e-4, "maxiter": 60}):
            s = rng.uniform(0.85, 1.0)
            got, ref = mv.fit(tg, s, starts, **kw), _reference_fit(mv, tg, s, starts, **kw)
            assert got.pose.as_dict() == ref.pose.as_dict()
            assert (got.iou, got.converged, got.n_eval) == (ref.iou, ref.converged, ref.n_eval)
    assert 0.5 < got.iou < 1


def _scan_dict(r):
    return {**r.as_dict(), "per_view_iou": [None if np.isnan(v) else v for v in r.per_view_iou]}


def test_shared_fits_give_the_scans_without_it():
    rng = np.random.default_rng(2)
    hulls = [_blob(rng, a=28 + k, b=50 - k) for k in range(8)]
    contour = _blob(rng, a=31, b=56)
    angles = np.arange(8) * 45.0
    runs = [dict(views=None), dict(views=[0, 1, 7]), dict(views=None), dict(views=[1, 2, 3], search="exhaustive")]
    runs = [{"search": "pruned", "min_iou": MIN_IOU["humerus"], **kw} for kw in runs]
    plain = [_scan_dict(scan_humerus(contour, hulls, angles, [10.0, 12.0, 14.0], keep_views=2, **kw)) for kw in runs]
    with shared_fits() as cache:
        shared = [_scan_dict(scan_humerus(contour, hulls, angles, [10.0, 12.0, 14.0], keep_views=2, **kw))
                  for kw in runs]
        with shared_fits() as inner:
            assert inner is cache  # a nested block shares the cache
    assert shared == plain
    assert cache["hits"] > 0 and cache["misses"] > 0
    # the clavicle fit too
    a, b = _blob(rng, 30, 10.0, 0.2), _blob(rng, 30, 10.0, 0.2)
    ref = fit_clavicle(a, b, [0.98, 1.0, 1.02], min_iou=MIN_IOU["clavicle"])
    with shared_fits() as cache:
        fit_clavicle(a, b, [0.98, 1.0, 1.02], min_iou=MIN_IOU["clavicle"])
        again = fit_clavicle(a, b, [0.98, 1.0, 1.02], min_iou=MIN_IOU["clavicle"])
    assert cache["hits"] == 3
    assert again.as_dict() == ref.as_dict() and again.scores == ref.scores


def test_shared_scans_give_the_method_without_them():
    """measure_shoulder repeated inside one shared_scans block: the same result every time, the
    second run's scans and clavicle fits all from the cache (copies: changing one changes no other)."""
    mesh = synthetic_mesh()
    pre, post, _ = synthetic_case(mesh, rot_post=40.0, prolong=18.0)
    s = cheap_settings(view_selection="preop", postop_view_window_deg=30.0)
    kw = dict(side="L", glenosphere="concentric", settings=s)
    plain = shoulder_mod.measure_shoulder(mesh, pre, post, **kw)
    stats = {}
    with shared_scans(stats) as counts:
        first = shoulder_mod.measure_shoulder(mesh, pre, post, **kw)
        misses = counts["misses"]
        second = shoulder_mod.measure_shoulder(mesh, pre, post, **kw)
        with shared_scans() as inner:
            assert inner is counts  # a nested block shares the outer one
        cl = fit_clavicle(post.clavicle, pre.clavicle, [0.98, 1.0], min_iou=MIN_IOU["clavicle"])
        cl.scores.append(-1.0)
        assert fit_clavicle(post.clavicle, pre.clavicle, [0.98, 1.0], min_iou=MIN_IOU["clavicle"]).scores == cl.scores[:-1]
    assert first == second == plain
    assert counts is stats and misses >= 3 and stats["hits"] >= misses  # pre scan, post scan, clavicle fits
    with shared_scans() as later:
        assert later == {"hits": 0, "misses": 0}  # the block's cache ended with it


@pytest.mark.parametrize("selection", ["joint", "preop"])
def test_measure_shoulder_is_the_uncached_method(selection):
    mesh = synthetic_mesh()
    pre, post, _ = synthetic_case(mesh, rot_post=40.0, prolong=18.0)
    s = cheap_settings(view_selection=selection, postop_view_window_deg=30.0)
    got = shoulder_mod.measure_shoulder(mesh, pre, post, side="L", glenosphere="concentric", settings=s)
    ref = shoulder_mod._measure_shoulder(mesh, pre, post, side="L", glenosphere="concentric", settings=s)
    assert got == ref


def test_batched_fits_are_the_fits_one_by_one():
    """Moving.ious / fit_many / nelder_mead_many (the scans' stages computed together) give what
    Moving.iou / fit / nelder_mead give one at a time."""
    rng = np.random.default_rng(8)
    mv = overlap.Moving(_blob(rng, a=29, b=54))
    mask = shapely.Point(0.0, 0.0).buffer(11.0)
    targets = [overlap.Target(_blob(rng), mask if k % 3 == 2 else None) for k in range(9)]
    xs = [np.r_[rng.normal(0, 4, 2), rng.uniform(-40, 40)] for _ in targets] + [[400.0, 0.0, 0.0]]
    scales = [float(rng.uniform(0.8, 1.1)) for _ in xs]
    tgs = targets + [targets[0]]
    assert mv.ious(xs, scales, tgs) == [mv.iou(x, s, t) for x, s, t in zip(xs, scales, tgs)]
    jobs = []
    for k, t in enumerate(targets):
        starts = [mv.aligned_start(t), mv.aligned_start(t) + [0, 0, 180.0]][: 1 + k % 2]
        kw = [{}, {"xatol": 0.1, "fatol": 1e-4, "maxiter": 60}, {"xatol": 0.05, "maxiter": 5}][k % 3]
        jobs.append((t, scales[k], starts, kw))
    together = mv.fit_many(jobs)
    alone = [mv.fit(t, s, st, **kw) for t, s, st, kw in jobs]
    for a, b in zip(together, alone):
        assert a.pose.as_dict() == b.pose.as_dict() and (a.iou, a.converged, a.n_eval) == (b.iou, b.converged, b.n_eval)
    assert len({f.n_eval for f in together}) > 2  # the problems end after different numbers of steps
    problems = _problems()
    many = overlap.nelder_mead_many(lambda ks, xs: [problems[k][0](x) for k, x in zip(ks, xs)],
                                    [(sim, o["xatol"], o["fatol"], o["maxiter"], o["maxfev"], None)
                                     for _, sim, o in problems])
    assert many == [overlap.nelder_mead(f, sim, **o) for f, sim, o in problems]


def test_stacked_poses_are_the_poses_one_by_one():
    """Moving._placed (every pose of a batch placed at once) is bit for bit the per-pose
    ``scale * centred @ _rot(alpha).T + m`` of Moving.iou, and Moving.ious bit for bit Moving.iou,
    over non-convex outlines of several sizes, angles far outside [-180, 180], masked targets and
    poses that miss the target."""
    rng = np.random.default_rng(21)
    for trial in range(300):
        n = int(rng.integers(8, 40))
        t = np.sort(rng.uniform(0, 2 * np.pi, n))
        r = 30 * (1 + 0.15 * rng.standard_normal(n))
        mv = overlap.Moving(np.c_[r * np.cos(t), 1.4 * r * np.sin(t)])
        tgs = [overlap.Target(_blob(rng), shapely.Point(0.0, 0.0).buffer(9.0) if k == 2 else None) for k in range(3)]
        k = int(rng.integers(1, 25))
        xs = [[float(v) for v in np.r_[rng.normal(0, 5, 2), rng.uniform(-400, 400)]] for _ in range(k)]
        if trial % 4 == 0:
            xs[0] = [500.0, 0.0, 0.0]
        scales = [float(v) for v in rng.uniform(0.7, 1.2, k)]
        targets = [tgs[int(rng.integers(0, 3))] for _ in range(k)]
        one_by_one = np.array([s * mv.centred @ overlap._rot(x[2]).T + x[:2] for x, s in zip(xs, scales)])
        assert np.array_equal(mv._placed(xs, scales), one_by_one)
        assert mv.ious(xs, scales, targets) == [mv.iou(x, s, tg) for x, s, tg in zip(xs, scales, targets)]


def test_simplex_order_is_numpys_argsort():
    """overlap._sorted orders the simplex as ``np.argsort`` does, ties (whose order numpy's sort
    need not keep) and infinities included."""
    import itertools

    for vals in itertools.product([0.0, 0.5, 1.0, np.inf], repeat=4):
        f = list(vals)
        sim = [[float(i)] for i in range(4)]
        ind = np.array(f).argsort()
        assert overlap._sorted(sim, f) == ([sim[i] for i in ind], [f[i] for i in ind])


def _reference_scan(contour_mm: np.ndarray, hulls: list[np.ndarray], angles_deg, magnifications_pct,
                    *, search: str = "pruned", keep_views: int = 6, min_iou: float = 0.85,
                    coarse_maxiter: int = 60, xatol: float = 0.01, mask=None, views=None) -> ScanResult:
    """scan_humerus as it was written before (every fit alone, Moving.fit)."""
    mv = overlap.Moving(contour_mm)
    targets = [overlap.Target(h, mask) for h in hulls]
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

    if search == "exhaustive":
        for v in allowed:
            tg = targets[v]
            for j, s in enumerate(scales):
                consider(v, j, mv.fit(tg, s, _starts(mv, tg), xatol=xatol))
                n_fits += 1
    elif search == "pruned":
        jm = nm // 2
        coarse = np.full(nv, -np.inf)
        coarse_x = [None] * nv
        for v in allowed:
            tg = targets[v]
            fits = [mv.fit(tg, scales[jm], [x0], xatol=0.1, fatol=1e-4, maxiter=coarse_maxiter)
                    for x0 in _starts(mv, tg)]
            f = max(fits, key=lambda f: f.iou)
            coarse[v] = f.iou
            coarse_x[v] = np.r_[f.pose.m, f.pose.alpha_deg]
            n_fits += 2
        top = np.argsort(-coarse)[:min(keep_views, len(allowed))]
        cand = sorted({int((v + d) % nv) for v in top for d in (-1, 0, 1)} & set(allowed))
        order = [jm] + [j for k in range(1, nm) for j in (jm - k, jm + k) if 0 <= j < nm]
        for v in cand:
            tg = targets[v]
            done: dict[int, np.ndarray] = {}
            for j in order:
                nb = [done[i] for i in (j - 1, j + 1) if i in done]
                starts = nb if nb else ([coarse_x[v]] if coarse_x[v] is not None else _starts(mv, tg))
                fit = mv.fit(tg, scales[j], starts, xatol=0.05, fatol=1e-6)
                n_fits += 1
                done[j] = np.r_[fit.pose.m, fit.pose.alpha_deg]
                consider(v, j, fit)
        # polish the best, and its neighbours in view and magnification
        _, vb, jb, _ = best
        for v in {(vb - 1) % nv, vb, (vb + 1) % nv} & set(allowed):
            for j in {max(jb - 1, 0), jb, min(jb + 1, nm - 1)}:
                x0 = np.r_[best[3].pose.m, best[3].pose.alpha_deg]
                consider(v, j, mv.fit(targets[v], scales[j], [x0], xatol=xatol))
                n_fits += 1
    else:
        raise ValueError(f"search must be 'pruned' or 'exhaustive', got {search!r}")
    # final restart from the optimum (Nelder-Mead can stall on a simplex that collapsed)
    iou, vb, jb, fit = best
    x0 = np.r_[fit.pose.m, fit.pose.alpha_deg]
    again = mv.fit(targets[vb], scales[jb], [x0], xatol=xatol)
    if again.iou > fit.iou:
        fit = again
    return ScanResult(int(vb), float(angles_deg[vb]), float(mags[jb]), fit,
                      bool(fit.converged and fit.iou >= min_iou), n_fits, [float(x) for x in per_view])


@pytest.mark.parametrize("search", ["pruned", "exhaustive"])
def test_scan_is_the_scan_with_the_fits_one_by_one(search, monkeypatch):
    """scan_humerus with its stages' fits made together equals the scan as written before, and the
    scan with every fit made alone."""
    rng = np.random.default_rng(4)
    hulls = [_blob(rng, a=27 + k, b=52 - k) for k in range(10)]
    contour = _blob(rng, a=30, b=55)
    args = (contour, hulls, np.arange(10) * 36.0, [10.0, 11.5, 13.0, 14.5])
    together = _scan_dict(scan_humerus(*args, keep_views=2, search=search, min_iou=MIN_IOU["humerus"]))
    assert together == _scan_dict(_reference_scan(*args, keep_views=2, search=search))
    masked = shapely.Point(0.0, 0.0).buffer(9.0)
    assert (_scan_dict(scan_humerus(*args, keep_views=3, search=search, min_iou=MIN_IOU["humerus"], mask=masked, views=[8, 9, 0, 1, 2]))
            == _scan_dict(_reference_scan(*args, keep_views=3, search=search, mask=masked, views=[8, 9, 0, 1, 2])))
    monkeypatch.setattr(overlap.Moving, "fit_many", lambda self, jobs: [self.fit(t, s, st, **kw) for t, s, st, kw in jobs])
    alone = _scan_dict(scan_humerus(*args, keep_views=2, search=search, min_iou=MIN_IOU["humerus"]))
    assert together == alone and together["n_fits"] > 10
