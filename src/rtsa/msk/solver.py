"""Quasi-static muscle redundancy and glenohumeral reaction, frame by frame.

Active analysis (gravity on): find activations a in [a_min, a_max] minimising sum(a^2) subject to
the equilibrium of the generalised forces at the equilibrium coordinates,

    P (R diag(F(a)) + tau_g) = 0,

where R are the J^T f moment arms (u space), F(a) the musculotendon forces from the elastic
tendon equilibrium (equilibrium.py), tau_g the generalised gravity forces of the segment masses
and P an orthonormal basis of the motions the acromioclavicular constraint allows (the rows of
the null space of the constraint Jacobian G restricted to those coordinates): constraint forces
G^T lambda are free, so only the projected equations must hold.

Each frame is a sequential QP: F(a) is linearised around the current a (exact dF/da from the
tendon equilibrium), the QP  min |a|^2  s.t.  A a = b, a_min <= a <= a_max  is solved exactly
by damped Newton steps on its dual (a = clip(A^T mu, a_min, a_max); a few 9 x 9 solves, warm
started from the previous QP's mu), with a bounded least-squares fallback (heavy penalty on
A a - b, active-set BVLS) for equations that cannot be met, and the step is repeated until a
stops changing. The first frame starts
from a_min, every later frame from the previous frame's activations and QP dual (warm start);
each tendon equilibrium starts from the last one's fibre lengths moved to the new activations
and lengths to first order. In the rigid-tendon limit F is linear in a and one step is exact.
Reserve actuators (the field's practice, e.g. OpenSim's CoordinateActuators in static
optimisation): one ideal torque per equilibrium coordinate, tau_res = F_opt r, with the cost
w r^2 beside sum(a^2) (``reserve_optimal_force_Nm`` F_opt, ``reserve_weight`` w). They enter the
QP as extra unbounded variables s = sqrt(w) r with the columns P F_opt / sqrt(w), so every frame
has a solution; with the default F_opt = 1 N m and w = 1 a newton metre of reserve costs as much
as one muscle at full activation, so muscles carry the load wherever they can and a feasible
frame gets a few hundredths of a newton metre at most. The reserve torques are reported per
frame and coordinate (``reserve_Nm:<coordinate>``) with their norm and its fraction of the norm of
the projected gravity torque of the same posture; a frame above ``reserve_flag_fraction`` is
flagged (``reserve_flag``), never hidden. F_opt = 0 switches the reserves off: a frame whose
equations cannot be met within bounds is then reported with converged = False and its residual
(the QP returns the least-squares compromise), never dropped.

Passive analysis: a = 0, no gravity; forces from the elastic elements only; the residual is
the generalised force left unbalanced (carried by the joints, ligaments and capsule). With
reserves on, that generalised force is reported as the passive frame's reserve torque (its
least-norm balance in the space the constraint allows) and the residual is then ~0.

Glenohumeral reaction: force equilibrium of the arm (humerus, ulna, radius, hand):
R = -(sum_i F_i d_i + m_arm g), d_i the net force of muscle i on the arm per newton of tension,
all in the humerus frame: R is the force of the scapula on the humerus, x anterior, y superior,
z lateral (OpenSim JointReaction on the child, in the child frame).
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from rtsa.msk import equilibrium
from rtsa.msk.io import Geometry
from rtsa.msk.muscles import HillModel
from rtsa.msk.vocabulary import ACTIVE, MODES


# --------------------------------------------------------------------------- QP
@dataclass
class QPResult:
    a: np.ndarray
    residual: float
    feasible: bool
    mu: np.ndarray | None = None   # dual: a = clip(A^T mu, lo, hi) (None if not recovered)
    warm: bool = False             # the dual Newton steps started from the given mu0


def _tol(b, feasible_tol):
    return feasible_tol * (1.0 + float(np.max(np.abs(b), initial=0.0)))


def _dual(A, b, lo, hi, mu):
    """The concave dual of min 1/2 |a|^2 s.t. A a = b, lo <= a <= hi at ``mu``:
    q(mu) = min over the box of 1/2 |a|^2 - mu^T (A a - b), attained at a = clip(A^T mu)."""
    u = A.T @ mu
    a = np.clip(u, lo, hi)
    return u, a, float(b @ mu - u @ a + 0.5 * (a @ a))


def _dual_newton(A, b, lo, hi, mu, tol, steps):
    """Semismooth Newton ascent on the dual (:func:`_dual`): the gradient is the residual
    r = b - A clip(A^T mu), the generalised Hessian -A_S A_S^T over the free set S; each step is
    backtracked until the dual increases (Armijo), so it converges from any start when the
    problem is feasible (with reserve actuators, whose unbounded columns keep A_S A_S^T positive
    definite, it always is). Returns (a, mu, residual) or None when it does not converge within
    ``steps`` (infeasible equations, a degenerate free set)."""
    m = len(b)
    u, a, q = _dual(A, b, lo, hi, mu)
    eye = np.eye(m)
    for _ in range(steps):
        r = b - A @ a
        res = float(np.max(np.abs(r)))
        if res <= tol:
            return a, mu, res
        S = (u > lo) & (u < hi)
        AS = A[:, S]
        H = AS @ AS.T
        try:
            d = np.linalg.solve(H + (1e-12 * np.trace(H) / m + 1e-300) * eye, r)
        except np.linalg.LinAlgError:
            return None
        slope = float(r @ d)
        if not (slope > 0.0 and np.isfinite(slope)):
            return None
        t = 1.0
        while True:
            mu_t = mu + t * d
            u_t, a_t, q_t = _dual(A, b, lo, hi, mu_t)
            if q_t >= q + 1e-4 * t * slope or np.max(np.abs(b - A @ a_t)) <= tol:
                break
            t *= 0.5
            if t < 1e-10 or not np.isfinite(q_t):
                return None
        mu, u, a, q = mu_t, u_t, a_t, q_t
    return None


def qp_min_norm(A, b, lo, hi, *, mu0=None, weight: float = 1e8, feasible_tol: float = 1e-9,
                newton_steps: int = 40) -> QPResult:
    """min sum(a^2) s.t. A a = b, lo <= a <= hi.

    The optimum is a = clip(A^T mu, lo, hi) for the mu that solves A a = b (KKT conditions of
    the separable objective). It is found by damped semismooth Newton steps on the dual
    (:func:`_dual_newton`, each one solve with the free set's A_S A_S^T), started from the
    previous frame's ``mu0`` (warm start) or from the least-norm multipliers (A A^T)^-1 b, and
    accepted when the equations hold. Otherwise (infeasible equations, no convergence) the exact
    fallback: the bounded least-squares problem min |a|^2 + weight |A a - b|^2 by the active-set
    BVLS method (scipy ``lsq_linear``), whose result is the least-squares compromise when the
    equations cannot be met within the bounds (``feasible`` False). Variables with lo == hi are
    fixed."""
    A = np.asarray(A, float)
    b = np.asarray(b, float)
    lo = np.asarray(lo, float)
    hi = np.asarray(hi, float)
    m = A.shape[0]
    if m == 0:
        return QPResult(np.clip(np.zeros(A.shape[1]), lo, hi), 0.0, True, np.zeros(0))
    tol = _tol(b, feasible_tol)
    warm = mu0 is not None and len(mu0) == m
    if warm:
        mu = np.asarray(mu0, float).copy()
    else:
        mu = np.linalg.lstsq(A @ A.T, b, rcond=None)[0]
    with np.errstate(over="ignore", invalid="ignore"):  # the dual diverges on infeasible equations
        newton = _dual_newton(A, b, lo, hi, mu, tol, newton_steps)
    if newton is not None:
        a, mu, res = newton
        return QPResult(a, res, True, mu, warm)
    a = lo.copy()
    free = hi > lo
    rhs = b - A[:, ~free] @ lo[~free]
    if free.any():
        Af = A[:, free]
        n = Af.shape[1]
        sw = np.sqrt(weight)
        C = np.vstack([np.eye(n), sw * Af])
        d = np.concatenate([np.zeros(n), sw * rhs])
        # imported here: only the fallback needs it, and scipy.optimize is ~0.3 s of a job's start-up
        from scipy.optimize import lsq_linear  # noqa: PLC0415

        sol = lsq_linear(C, d, bounds=(lo[free], hi[free]), method="bvls")
        a[free] = np.clip(sol.x, lo[free], hi[free])
    res = float(np.max(np.abs(A @ a - b)))
    S = (a > lo + 1e-12) & (a < hi - 1e-12)
    mu = np.linalg.lstsq(A[:, S].T, a[S], rcond=None)[0] if S.sum() >= m else None
    return QPResult(a, res, res <= max(tol, 1e-6 * (1.0 + float(np.max(np.abs(b))))), mu)


# --------------------------------------------------------------------------- setup
@dataclass
class SolverOptions:
    """Config msk.solver (and msk.equilibrium_coordinates, msk.arm_bodies), built with
    :meth:`from_config`; only the two fields that are not config keys have a value here."""

    equilibrium_coordinates: list[str]
    arm_bodies: list[str]
    activation_min: float
    activation_max: float
    tendon: str                      # elastic | rigid
    passive_fibre: bool
    max_outer_iterations: int
    activation_tol: float
    residual_tol_Nm: float
    reserve_optimal_force_Nm: float  # 0 = no reserve actuators
    reserve_weight: float
    reserve_flag_fraction: float
    qp_weight: float = 1e8           # not a config key: penalty on the equilibrium residual [1/(N m)^2]
    exclude_muscles: list[str] = field(default_factory=list)  # not a config key

    @classmethod
    def from_config(cls, cfg: dict, **over) -> SolverOptions:
        keys = cls.__dataclass_fields__
        args = {k: v for k, v in cfg.items() if k in keys}
        args.update({k: v for k, v in over.items() if v is not None})
        return cls(**args)


def constraint_projection(G: np.ndarray, tol: float = 1e-10) -> np.ndarray:
    """Orthonormal rows spanning the null space of G (motions the constraints allow)."""
    if G.size == 0:
        return np.eye(G.shape[1])
    _, s, vt = np.linalg.svd(G)
    rank = int(np.sum(s > tol * max(1.0, s[0] if s.size else 1.0)))
    return vt[rank:]


@dataclass
class TrialResult:
    table: pd.DataFrame
    seconds: float
    frames: int


@dataclass
class _Trial:
    """One trial's set-up: the model's muscles, the equilibrium coordinates and bodies in the
    geometry's order, the segment masses and the activation bounds."""

    names: list[str]  # the model's muscles
    mpos: np.ndarray  # their columns in the geometry
    E: np.ndarray  # the equilibrium coordinates' columns in the geometry
    mass: np.ndarray  # kg, per body of the geometry
    m_arm: float  # kg, the arm's bodies
    lo: np.ndarray  # activation bounds (0 for excluded muscles and in the passive analysis)
    hi: np.ndarray
    active: bool
    rigid: bool
    reserve_scale: float = 0.0  # F_opt / sqrt(w): torque per unit of the QP's reserve variable [N m]


def _setup(geo: Geometry, model: HillModel, masses: pd.Series, opts: SolverOptions, mode: str) -> _Trial:
    """Check that the geometry has the model's muscles, the coordinates and a mass per body."""
    if mode not in MODES:
        raise ValueError(f"mode must be one of {', '.join(MODES)}, not {mode!r}")
    names = model.p.names
    missing = [m for m in names if m not in geo.muscles]
    if missing:
        raise ValueError(f"muscles {missing} are not in the geometry file")
    use = [m for m in names if m not in set(opts.exclude_muscles)]
    mpos = np.array([geo.muscles.index(m) for m in names])
    active_mask = np.array([m in use for m in names])
    bad = [c for c in opts.equilibrium_coordinates if c not in geo.coordinates]
    if bad:
        raise ValueError(f"equilibrium coordinates {bad} are not in the geometry file")
    E = np.array([geo.coordinates.index(c) for c in opts.equilibrium_coordinates])
    missing_b = [b for b in geo.bodies if b not in masses.index]
    if missing_b:
        raise ValueError(f"no mass for bodies {missing_b}")
    mass = masses.reindex(geo.bodies).to_numpy(float)
    arm = np.array([b in set(opts.arm_bodies) for b in geo.bodies])
    m_arm = float(mass[arm].sum())
    rigid = opts.tendon == "rigid"
    active = mode == ACTIVE
    M = len(names)
    lo = np.where(active_mask, opts.activation_min, 0.0) if active else np.zeros(M)
    hi = np.where(active_mask, opts.activation_max, 0.0) if active else np.zeros(M)
    if opts.reserve_optimal_force_Nm < 0 or opts.reserve_weight <= 0:
        raise ValueError("reserve_optimal_force_Nm must be >= 0 and reserve_weight > 0")
    scale = float(opts.reserve_optimal_force_Nm) / float(np.sqrt(opts.reserve_weight))
    return _Trial(names, mpos, E, mass, m_arm, lo, hi, active, rigid, scale)


@dataclass
class _WarmStart:
    """What a frame hands on to the next: activations, the QP's dual and the fibre lengths."""

    a: np.ndarray
    mu: np.ndarray | None = None
    s: np.ndarray | None = None    # the reserve variables
    eq: equilibrium.Equilibrium | None = None   # the last tendon equilibrium ...
    eq_at: tuple | None = None                   # ... and its (l_MTC, a)

    def l_guess(self, lmtc, a):
        """Where the next tendon equilibrium's Newton starts: the last one's fibre lengths moved
        to (lmtc, a) to first order."""
        if self.eq is None:
            return None
        return equilibrium.predict(self.eq, *self.eq_at, lmtc, a)

    def solve(self, model, lmtc, a, **kw) -> equilibrium.Equilibrium:
        eq = equilibrium.solve(model, lmtc, a, l_guess=self.l_guess(lmtc, a), **kw)
        self.eq, self.eq_at = eq, (lmtc, np.array(a, float))
        return eq


def _activations(model: HillModel, lmtc: np.ndarray, PR: np.ndarray, b0: np.ndarray, t: _Trial,
                 opts: SolverOptions, warm: _WarmStart, Pres: np.ndarray) -> tuple[int, bool, np.ndarray]:
    """The sequential QP of one frame (module docstring), from and into ``warm``.

    ``Pres`` (nP, nR): the reserve variables' columns (empty without reserves). Returns (outer
    iterations, whether the last QP was feasible, the reserve variables)."""
    outer = 0
    qp_ok = True
    M = len(t.lo)
    nR = Pres.shape[1]
    lo = np.concatenate([t.lo, np.full(nR, -np.inf)])
    hi = np.concatenate([t.hi, np.full(nR, np.inf)])
    s = np.zeros(nR) if warm.s is None or len(warm.s) != nR else warm.s.copy()
    a = np.clip(warm.a, t.lo, t.hi)
    relax, last_step = 1.0, np.inf
    for outer in range(1, opts.max_outer_iterations + 1):
        eq = warm.solve(model, lmtc, a, passive=opts.passive_fibre, rigid=t.rigid)
        D = eq.dforce_da
        A = np.hstack([PR * D, Pres])
        b = b0 - PR @ (eq.force - D * a)
        qp = qp_min_norm(A, b, lo, hi, mu0=warm.mu, weight=opts.qp_weight)
        qp_ok = qp.feasible
        warm.mu = qp.mu
        qa, s = qp.a[:M], qp.a[M:]
        step = np.max(np.abs(qa - a))
        if step <= opts.activation_tol:
            a = qa
            break
        # a step that does not shrink (the fixed-point iteration cycling on a strongly
        # non-linear tendon) is relaxed; the QP's mu no longer matches, so restart it
        if outer > 1 and step >= 0.9 * last_step:
            relax = max(0.5 * relax, 0.125)
            warm.mu = None
        a = a + relax * (qa - a)
        last_step = step
    warm.a = a
    warm.s = s
    return outer, qp_ok, s


def _solve_frame(geo: Geometry, f: int, model: HillModel, t: _Trial, opts: SolverOptions,
                 warm: _WarmStart) -> dict:
    """One frame: activations (active analysis), forces, residual and reaction; its table row."""
    R = geo.moment_arm[f][np.ix_(t.E, t.mpos)]              # (nE, M)
    P = constraint_projection(geo.constraint_jac[f][:, t.E])
    PR = P @ R
    tau_posture = geo.gravity[f][t.E] @ t.mass          # the posture's gravity torque (reference)
    tau_g = tau_posture if t.active else np.zeros(len(t.E))
    b0 = -P @ tau_g
    lmtc = geo.length[f, t.mpos]
    Pres = P * t.reserve_scale if t.reserve_scale > 0 else np.zeros((P.shape[0], 0))
    if t.active:
        outer, qp_ok, s = _activations(model, lmtc, PR, b0, t, opts, warm, Pres)
    else:
        outer, qp_ok, s = 0, True, None
    a = warm.a
    # the passive analysis always has the parallel elastic element
    eq = warm.solve(model, lmtc, a, passive=opts.passive_fibre or not t.active, rigid=t.rigid)
    F = eq.force
    if Pres.shape[1] == 0:
        tau_res = np.zeros(len(t.E))
    elif t.active:
        tau_res = t.reserve_scale * s      # u-space torque of each equilibrium coordinate
    else:  # passive: the reserve balances the elastic forces (least norm, allowed motions)
        tau_res = -P.T @ (PR @ F - b0)
    resid_vec = PR @ F + P @ tau_res - b0
    residual = float(np.max(np.abs(resid_vec))) if resid_vec.size else 0.0
    g_norm = float(np.linalg.norm(P @ tau_posture))
    r_norm = float(np.linalg.norm(P @ tau_res))
    r_frac = r_norm / g_norm if g_norm > 0 else (np.inf if r_norm > 0 else 0.0)
    d = geo.arm_force_dir[f][t.mpos]                       # (M, 3) humerus frame
    Rf = -(F @ d)
    if t.active:
        Rf = Rf - t.m_arm * geo.gravity_dir[f]
        ok = bool(qp_ok and outer < opts.max_outer_iterations and residual <= opts.residual_tol_Nm
                  and np.all(eq.converged))
    else:
        ok = bool(np.all(eq.converged))
    row = {
        "frame": f,
        "x": geo.frames["x"].iat[f],
        "shoulder_elv_deg": geo.frames["shoulder_elv_deg"].iat[f],
        "arm_elevation_deg": geo.frames["arm_elevation_deg"].iat[f],
        "cor_displacement_mm": geo.frames["cor_displacement_mm"].iat[f],
        "R_N": float(np.linalg.norm(Rf)), "Rx_N": Rf[0], "Ry_N": Rf[1], "Rz_N": Rf[2],
        "converged": ok, "residual_Nm": residual, "iterations": outer,
        "reserve_norm_Nm": r_norm, "gravity_torque_Nm": g_norm, "reserve_fraction": r_frac,
        "reserve_flag": bool(r_frac > opts.reserve_flag_fraction),
    }
    row.update({f"reserve_Nm:{c}": tau_res[k] for k, c in enumerate(opts.equilibrium_coordinates)})
    row.update({f"a:{m}": a[j] for j, m in enumerate(t.names)})
    row.update({f"F:{m}": F[j] for j, m in enumerate(t.names)})
    return row


def solve_trial(geo: Geometry, model: HillModel, masses: pd.Series, opts: SolverOptions,
                mode: str) -> TrialResult:
    """Solve every frame of one trial; return the per-frame table (see the module docstring)."""
    t = _setup(geo, model, masses, opts, mode)
    warm = _WarmStart(t.lo.copy())
    rows = []
    t0 = _time.perf_counter()
    for f in range(geo.n_frames):
        tf = _time.perf_counter()
        cf = _time.process_time()
        row = _solve_frame(geo, f, model, t, opts, warm)
        row["solve_ms"] = (_time.perf_counter() - tf) * 1000.0       # wall clock
        row["solve_cpu_ms"] = (_time.process_time() - cf) * 1000.0  # CPU time of this process
        rows.append(row)
    seconds = _time.perf_counter() - t0
    return TrialResult(pd.DataFrame(rows), seconds, geo.n_frames)
