"""Quasi-static tendon equilibrium, vectorised over frames and muscles.

Given musculotendon length l_MTC and activation a, find l_CE with

    a F_CE(l_CE) + F_PEE(l_CE) = F_SEE(l_MTC - l_CE)                       (eq. 8)

and return the musculotendon force F = cos(alpha_opt) F_SEE along the path, with dF/da by
implicit differentiation (the solver's gradient). Safeguarded Newton inside a bracket:
at l_hi = l_MTC - l_SEE_slack the tendon is slack (residual >= 0); l_lo is found by widening
until the tendon force exceeds every fibre force (residual <= 0); a Newton step that leaves the
bracket or meets a non-positive slope is replaced by bisection, so it always converges.
Muscles without a tendon (slack length 0) or with ``rigid=True`` use l_CE = l_MTC - l_slack.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtsa.msk.muscles import HillModel


@dataclass
class Equilibrium:
    l_ce: np.ndarray        # [m]
    force: np.ndarray       # musculotendon force along the path, cos(alpha) F_SEE [N]
    dforce_da: np.ndarray   # [N per unit activation]
    f_ce: np.ndarray        # active fibre force a F_CE [N] (before pennation)
    f_pee: np.ndarray       # passive fibre force [N] (before pennation)
    iterations: int
    converged: np.ndarray   # bool, same shape
    dl_da: np.ndarray | None = None     # dl_CE/da [m per unit activation] (implicit differentiation)
    dl_dmtc: np.ndarray | None = None   # dl_CE/dl_MTC [-]


def fibre(model: HillModel, l_ce, a, passive: bool = True):
    fce, dce = model.ce(l_ce)
    if passive:
        fpe, dpe = model.pee(l_ce)
    else:
        fpe, dpe = np.zeros_like(fce), np.zeros_like(dce)
    return fce, dce, fpe, dpe


def solve(model: HillModel, l_mtc, a, *, passive: bool = True, rigid: bool = False,
          l_guess=None, tol_rel: float = 1e-8, max_iter: int = 100) -> Equilibrium:
    """Equilibrium for arrays ``l_mtc`` and ``a`` broadcast to a common shape (..., M)."""
    p = model.p
    l_mtc, a = np.broadcast_arrays(np.asarray(l_mtc, float), np.asarray(a, float))
    cos_a = np.cos(p.pennation)
    tendon = (p.l_slack > 0) & (not rigid)
    hi = l_mtc - p.l_slack
    if not np.any(tendon):
        l = hi.copy()
        fce, dce, fpe, dpe = fibre(model, l, a, passive)
        f = a * fce + fpe
        return Equilibrium(l, cos_a * f, cos_a * fce, a * fce, fpe, 0, np.ones(l.shape, bool),
                           np.zeros(l.shape), np.ones(l.shape))
    tendon = np.broadcast_to(tendon, l_mtc.shape)
    scale = p.f_max * tol_rel
    # lower end of the bracket: widen until F_SEE exceeds a F_max(+F_min) + F_PEE(hi)
    fpe_hi = model.pee(hi)[0] if passive else 0.0
    need = np.maximum(a, 0) * p.f_max * 1.01 + fpe_hi + 1e-9
    ls = np.where(p.l_slack > 0, p.l_slack, 1.0)
    try:  # analytic inverse of the SEE relation
        delta = np.broadcast_to((model.see_length(need) - ls) * (1.0 + 1e-9) + 1e-12, l_mtc.shape).copy()
        widen = 0
    except NotImplementedError:
        delta = np.broadcast_to(0.02 * ls, l_mtc.shape).copy()
        widen = 60
    for _ in range(widen):
        fs = model.see(p.l_slack + delta)[0]
        short = fs < need
        if not np.any(short & tendon):
            break
        delta = np.where(short, 2.0 * delta, delta)
    lo = np.maximum(hi - delta, 1e-6 * p.l_opt)
    lo = np.where(tendon, lo, hi)
    if l_guess is None:
        l = 0.5 * (lo + hi)
    else:
        l = np.clip(np.asarray(l_guess, float), lo, hi)
    it = 0
    conv = ~tendon
    current = False  # fce ... dse are those of the current l
    for it in range(1, max_iter + 1):
        fce, dce, fpe, dpe = fibre(model, l, a, passive)
        fse, dse = model.see(l_mtc - l)
        g = a * fce + fpe - fse
        dg = a * dce + dpe + dse
        conv = (np.abs(g) <= scale) | ~tendon | ((hi - lo) <= 1e-13)
        if conv.all():
            current = True
            break
        lo = np.where(g < 0, l, lo)
        hi_new = np.where(g > 0, l, hi)
        hi = hi_new
        with np.errstate(divide="ignore", invalid="ignore"):
            newton = l - g / dg
        ok = (dg > 0) & (newton > lo) & (newton < hi)
        l_new = np.where(ok, newton, 0.5 * (lo + hi))
        l = np.where(conv, l, l_new)
    if not current:
        fce, dce, fpe, dpe = fibre(model, l, a, passive)
        fse, dse = model.see(l_mtc - l)
    fib = a * fce + fpe
    den = a * dce + dpe + dse
    with np.errstate(divide="ignore", invalid="ignore"):
        dfda_t = np.where(den > 1e-12, dse * fce / den, fce)
        dl_da = np.where(den > 1e-12, -fce / den, 0.0)
        dl_dmtc = np.where(den > 1e-12, dse / den, 1.0)
    # rigid or no tendon: force is the fibre force at l_MTC - l_slack, where l already is (its
    # bracket is that one point), so fce ... dpe above are those of the rigid muscle
    l = np.where(tendon, l, l_mtc - p.l_slack)
    if not tendon.all():
        dfda_t = np.where(tendon, dfda_t, fce)
        dl_da = np.where(tendon, dl_da, 0.0)
        dl_dmtc = np.where(tendon, dl_dmtc, 1.0)
    force = np.where(tendon, fse, fib)
    return Equilibrium(l, cos_a * force, cos_a * dfda_t, a * fce, fpe, it, conv, dl_da, dl_dmtc)


def predict(eq: Equilibrium, l_mtc_from, a_from, l_mtc, a):
    """First-order guess of l_CE at (l_mtc, a) from the equilibrium ``eq`` solved at
    (l_mtc_from, a_from), for the next solve's ``l_guess`` (it only sets where Newton starts)."""
    return eq.l_ce + eq.dl_da * (np.asarray(a) - a_from) + eq.dl_dmtc * (np.asarray(l_mtc) - l_mtc_from)
