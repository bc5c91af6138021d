"""Muscle redundancy solver and glenohumeral reaction on synthetic and on real geometry."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from conftest import MSK_MODEL as MODEL, ROOT, load_config, msk_trial, round_trip, solver_options
from rtsa.msk import muscles as mu, solver as so
from rtsa.msk.io import Geometry

CFG = load_config()["msk"]


def test_qp_matches_a_general_solver_and_warm_start():
    from scipy.optimize import minimize

    rng = np.random.default_rng(3)
    A = rng.normal(size=(4, 12)) * 20
    x_true = rng.uniform(0, 0.6, 12)
    b = A @ x_true                                    # feasible by construction
    lo, hi = np.zeros(12), np.ones(12)
    q = so.qp_min_norm(A, b, lo, hi)
    assert q.feasible and q.residual < 1e-8
    ref = minimize(lambda a: a @ a, x_true, jac=lambda a: 2 * a, bounds=list(zip(lo, hi)),
                   constraints=[{"type": "eq", "fun": lambda a: A @ a - b, "jac": lambda a: A}],
                   method="SLSQP", options={"ftol": 1e-14, "maxiter": 500})
    assert q.a @ q.a <= ref.fun + 1e-7
    assert np.allclose(q.a, ref.x, atol=1e-4)
    # warm start from the dual of a nearby problem gives the same optimum by Newton steps
    q2 = so.qp_min_norm(A, b * 1.01, lo, hi)
    w = so.qp_min_norm(A, b * 1.01, lo, hi, mu0=q.mu)
    assert w.warm and np.allclose(w.a, q2.a, atol=1e-7)


def test_qp_reports_infeasible_equations():
    A = np.array([[1.0, 1.0, 0.5]])
    q = so.qp_min_norm(A, np.array([10.0]), np.zeros(3), np.ones(3))
    assert not q.feasible
    assert np.allclose(q.a, 1.0) and q.residual == pytest.approx(7.5)


def _toy_geometry(n_frames=3, tau=5.0):
    """One coordinate, three muscles at optimal length with rigid-free tendons (slack 0)."""
    M, U = 3, 1
    r = np.array([0.02, 0.01, -0.01])
    frames = pd.DataFrame({"trial": "toy", "state": "anatomical", "x_axis": "shoulder_elv",
                           "x": np.arange(n_frames, dtype=float), "time": 0.0,
                           "shoulder_elv_deg": 0.0, "arm_elevation_deg": 0.0,
                           "cor_displacement_mm": 0.0})
    d = np.tile(np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]), (n_frames, 1, 1))
    return Geometry(
        frames=frames, muscles=["m1", "m2", "m3"], coordinates=["q"], bodies=["arm"],
        length=np.full((n_frames, M), 0.1), moment_arm=np.tile(r, (n_frames, U, 1)),
        arm_force_dir=d, gravity=np.full((n_frames, U, 1), -tau),  # per kg
        gravity_dir=np.tile([0.0, -9.81, 0.0], (n_frames, 1)), constraint_jac=np.zeros((n_frames, 0, U)),
        model_muscles=pd.DataFrame(), model_masses=pd.Series({"arm": 1.0}),
    ), r


def test_toy_problem_has_the_analytic_optimum():
    geo, r = _toy_geometry()
    fmax = np.array([1000.0, 500.0, 800.0])
    p = mu.MuscleParams(["m1", "m2", "m3"], fmax, [0.1, 0.1, 0.1], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    model = mu.make_model("thelen", p, CFG["muscle_models"]["thelen"])
    opts = solver_options(equilibrium_coordinates=["q"], arm_bodies=["arm"], reserve_optimal_force_Nm=0.0)
    t = so.solve_trial(geo, model, pd.Series({"arm": 1.0}), opts, "active").table
    # min sum a^2 s.t. sum r_i F_i a_i = 5 (gravity torque -5 per kg): a_i ~ max(r_i F_i, 0)
    k = np.clip(r * fmax, 0, None)
    a_exp = k * 5.0 / (k @ k)
    a = t[[f"a:m{i}" for i in (1, 2, 3)]].to_numpy()
    assert np.allclose(a, a_exp, atol=1e-8)
    assert t["converged"].all() and (t["residual_Nm"] < 1e-6).all()
    # reaction: -(sum F_i d_i + m g)
    F = a_exp * fmax
    R = -(F[0] * np.array([0, 1, 0]) + F[1] * np.array([1, 0, 0]) + np.array([0, -9.81, 0]))
    assert np.allclose(t[["Rx_N", "Ry_N", "Rz_N"]].to_numpy(), R)
    assert np.allclose(t["R_N"], np.linalg.norm(R))


def test_infeasible_frame_is_reported_not_dropped():
    geo, _ = _toy_geometry(tau=5000.0)
    p = mu.MuscleParams(["m1", "m2", "m3"], [1000.0, 500.0, 800.0], [0.1] * 3, [0.0] * 3, [0.0] * 3)
    model = mu.make_model("thelen", p, CFG["muscle_models"]["thelen"])
    opts = solver_options(equilibrium_coordinates=["q"], arm_bodies=["arm"], reserve_optimal_force_Nm=0.0)
    t = so.solve_trial(geo, model, pd.Series({"arm": 1.0}), opts, "active").table
    assert len(t) == 3 and not t["converged"].any()
    assert (t["residual_Nm"] > 1000).all()
    assert np.allclose(t["a:m1"], 1.0) and np.allclose(t["a:m2"], 1.0)


def test_reserve_solves_a_frame_the_muscles_cannot_carry():
    """Gravity torque 5000 N m, muscles at most 25 N m: the reserve carries the rest, flagged."""
    geo, r = _toy_geometry(tau=5000.0)
    fmax = np.array([1000.0, 500.0, 800.0])
    p = mu.MuscleParams(["m1", "m2", "m3"], fmax, [0.1] * 3, [0.0] * 3, [0.0] * 3)
    model = mu.make_model("thelen", p, CFG["muscle_models"]["thelen"])
    opts = solver_options(equilibrium_coordinates=["q"], arm_bodies=["arm"], reserve_optimal_force_Nm=1.0,
                          reserve_weight=1.0, reserve_flag_fraction=0.05)
    t = so.solve_trial(geo, model, pd.Series({"arm": 1.0}), opts, "active").table
    assert t["converged"].all() and (t["residual_Nm"] < 1e-6).all()
    assert np.allclose(t["a:m1"], 1.0) and np.allclose(t["a:m2"], 1.0)
    # muscles give 20 + 5 N m: the reserve the other 4975 N m
    assert np.allclose(t["reserve_Nm:q"], 5000.0 - 25.0, rtol=1e-9)
    assert np.allclose(t["gravity_torque_Nm"], 5000.0)
    assert t["reserve_flag"].all()


def test_feasible_frame_gets_almost_no_reserve():
    """Analytic optimum with a reserve of optimal force c and weight w: a_i = k_i mu, reserve
    torque c^2/w mu, mu = tau / (k.k + c^2/w); with the defaults almost all on the muscles."""
    geo, r = _toy_geometry()
    fmax = np.array([1000.0, 500.0, 800.0])
    p = mu.MuscleParams(["m1", "m2", "m3"], fmax, [0.1] * 3, [0.0] * 3, [0.0] * 3)
    model = mu.make_model("thelen", p, CFG["muscle_models"]["thelen"])
    opts = solver_options(equilibrium_coordinates=["q"], arm_bodies=["arm"])  # the config's reserves
    t = so.solve_trial(geo, model, pd.Series({"arm": 1.0}), opts, "active").table
    c2 = opts.reserve_optimal_force_Nm ** 2 / opts.reserve_weight
    k = np.clip(r * fmax, 0, None)
    mu_ = 5.0 / (k @ k + c2)
    assert np.allclose(t[[f"a:m{i}" for i in (1, 2, 3)]].to_numpy(), k * mu_, atol=1e-8)
    assert np.allclose(t["reserve_Nm:q"], c2 * mu_, rtol=1e-6)
    assert (t["reserve_fraction"] < 0.01).all() and not t["reserve_flag"].any()
    assert t["converged"].all()


@pytest.mark.parametrize("name", ["thelen", "haeufle"])
def test_real_geometry_equilibrium_holds(name, tmp_path):
    from rtsa.msk.paths import export_trial
    from rtsa.msk.stage import muscle_parameters, segment_parameters, solve_load

    geo = export_trial(MODEL, msk_trial("abd01"), x_axis="shoulder_elv",
                       step=1.0, arm_bodies=CFG["arm_bodies"], max_frames=4)
    tab9 = muscle_parameters(MODEL, ROOT / "config" / "muscles.tsv", "table")
    tab10 = segment_parameters(MODEL, ROOT / "config" / "segments.tsv", "table")
    res = solve_load(geo, tab9, tab10, name, CFG["muscle_models"], CFG["solver"],
                     CFG["equilibrium_coordinates"], CFG["arm_bodies"])
    act, pas = res["active"].table, res["passive"].table
    assert len(act) == len(pas) == 4
    from rtsa.msk import targets

    for table, frame in ((targets.LOAD, act), (targets.LOAD, pas), (targets.TAB09, tab9), (targets.TAB10, tab10)):
        round_trip(table, frame, tmp_path / "tables")  # the tables' contracts
    # independent check of the equilibrium on converged frames, from the exported arrays
    E = [geo.coordinates.index(c) for c in CFG["equilibrium_coordinates"]]
    mass = tab10.set_index("body")["mass_kg"].reindex(geo.bodies).to_numpy()
    for f in np.flatnonzero(act["converged"].to_numpy()):
        F = act.loc[f, [f"F:{m}" for m in geo.muscles]].to_numpy(float)
        P = so.constraint_projection(geo.constraint_jac[f][:, E])
        tau_res = act.loc[f, [f"reserve_Nm:{c}" for c in CFG["equilibrium_coordinates"]]].to_numpy(float)
        resid = P @ (geo.moment_arm[f][E] @ F + geo.gravity[f][E] @ mass + tau_res)
        assert np.abs(resid).max() < 1e-3
    acts = act[[c for c in act.columns if c.startswith("a:")]].to_numpy()
    assert (acts >= -1e-12).all() and (acts <= 1 + 1e-12).all()
    assert (pas[[c for c in pas.columns if c.startswith("a:")]].to_numpy() == 0).all()
    if name == "thelen":
        assert act["converged"].all()
        # abducting against gravity loads the joint more than the passive tissue does
        assert act["R_N"].iat[-1] > pas["R_N"].iat[-1]
        assert act["a:DeltoideusScapula_M"].iat[-1] > 0.01


@pytest.mark.parametrize("seed", range(6))
def test_qp_dual_newton_matches_scipy_on_random_bounded_problems(seed):
    """The dual Newton QP against scipy: SLSQP (to 1e-5) and BVLS (``lsq_linear``, the fallback,
    forced here by ``newton_steps=0``; its penalised problem is solved less exactly, so its
    objective is never below ours and its activations agree to 5e-3), on random problems with
    bounded muscles and unbounded reserve-like columns, from a cold and from a warm start."""
    from scipy.optimize import minimize

    rng = np.random.default_rng(100 + seed)
    m, n, k = int(rng.integers(3, 10)), int(rng.integers(12, 40)), int(rng.integers(0, 2)) * 3
    A = np.hstack([rng.normal(size=(m, n)) * rng.uniform(1, 50, n), np.eye(m)[:, :k] * 0.5])
    lo = np.concatenate([rng.uniform(0.0, 0.05, n), np.full(k, -np.inf)])
    hi = np.concatenate([rng.uniform(0.5, 1.0, n), np.full(k, np.inf)])
    x = np.concatenate([rng.uniform(lo[:n], hi[:n]), rng.normal(size=k)])
    b = A @ x                                         # feasible by construction
    q = so.qp_min_norm(A, b, lo, hi)
    ref = so.qp_min_norm(A, b, lo, hi, newton_steps=0)  # scipy BVLS
    assert q.feasible and ref.feasible and q.residual <= 1e-8 * (1 + np.abs(b).max())
    assert np.all(q.a >= lo) and np.all(q.a <= hi)
    assert np.allclose(q.a, ref.a, atol=5e-3)
    assert q.a @ q.a <= ref.a @ ref.a + 1e-9
    bnd = [(l if np.isfinite(l) else None, h if np.isfinite(h) else None) for l, h in zip(lo, hi)]
    sl = minimize(lambda a: a @ a, x, jac=lambda a: 2 * a, bounds=bnd, method="SLSQP",
                  constraints=[{"type": "eq", "fun": lambda a: A @ a - b, "jac": lambda a: A}],
                  options={"ftol": 1e-14, "maxiter": 1000})
    assert np.allclose(q.a, sl.x, atol=1e-5) and q.a @ q.a <= sl.fun + 1e-9
    # warm start from a nearby problem's dual: the same optimum
    b2 = b + rng.normal(size=m) * 0.05 * np.abs(b).max()
    if k == 0:
        b2 = A @ np.concatenate([np.clip(x[:n] * 1.02, lo[:n], hi[:n]), x[n:]])
    w = so.qp_min_norm(A, b2, lo, hi, mu0=q.mu)
    c = so.qp_min_norm(A, b2, lo, hi)
    assert w.warm and w.feasible and not c.warm and np.allclose(w.a, c.a, atol=1e-9)
