"""The four quasi-static Hill-type muscle formulations of thesis section 4.4.

Each model gives the force-length relations of the contractile element (CE, at full
activation), the parallel elastic element (PEE) and the serial elastic element (SEE), with
their derivatives, as vectorised functions of length over any array shape whose last axis is
the muscle. Common to all (docs/sources.md, "Muscle models"): no velocity terms, l_PEE = l_CE,
l_MTC = l_CE + l_SEE, F_CE + F_PEE = F_SEE; pennation enters as the constant factor
cos(alpha_opt) on the resultant force (see equilibrium.py).

Constants come from the config (one block per model); equations:
- Thelen 2003: eqs. 10, 17, 27;  McLean 2003: eqs. 12, 19-20, 29;
- Geyer 2003/2010: eqs. 13, 21, 30;  Haeufle 2014: eqs. 9, 14-16, 22-26.
A tendon slack length of zero means no tendon (rigid, l_CE = l_MTC); the SEE functions then
return zero and equilibrium.py treats those muscles as rigid.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtsa.msk.vocabulary import MODELS


@dataclass
class MuscleParams:
    """Per-muscle architecture, arrays of shape (M,)."""

    names: list[str]
    f_max: np.ndarray        # [N]
    l_opt: np.ndarray        # optimal CE length [m]
    l_slack: np.ndarray      # SEE slack length [m]; 0 = no tendon
    pennation: np.ndarray    # [rad]

    def __post_init__(self):
        for k in ("f_max", "l_opt", "l_slack", "pennation"):
            setattr(self, k, np.asarray(getattr(self, k), dtype=float))

    @classmethod
    def from_table(cls, df) -> MuscleParams:
        return cls(list(df["muscle"]), df["f_max_N"].to_numpy(), df["l_opt_m"].to_numpy(),
                   df["l_slack_m"].to_numpy(), np.radians(df["pennation_deg"].to_numpy()))

    def subset(self, names) -> MuscleParams:
        pos = [self.names.index(n) for n in names]
        return MuscleParams(list(names), self.f_max[pos], self.l_opt[pos], self.l_slack[pos],
                            self.pennation[pos])


def _safe_slack(ls):
    return np.where(ls > 0, ls, 1.0)


class HillModel:
    """Base: subclasses implement ce, pee, see returning (force [N], dforce/dlength [N/m])."""

    name = ""

    def __init__(self, muscles: MuscleParams, constants: dict):
        self.p = muscles
        self.c = dict(constants)

    # CE force at full activation; multiply by activation
    def ce(self, l_ce):
        raise NotImplementedError

    def pee(self, l_ce):
        raise NotImplementedError

    def see(self, l_see):
        raise NotImplementedError

    def see_length(self, force):
        """Inverse of the SEE relation: the tendon length carrying ``force`` [N] (>= 0)."""
        raise NotImplementedError

    def has_tendon(self):
        return self.p.l_slack > 0


class Thelen2003(HillModel):
    name = "thelen"

    def ce(self, l_ce):
        p, g = self.p, self.c["gamma"]
        x = l_ce / p.l_opt - 1.0
        f = p.f_max * np.exp(-x * x / g)
        return f, f * (-2.0 * x / g) / p.l_opt

    def pee(self, l_ce):
        p, k, e0 = self.p, self.c["k_pe"], self.c["eps0_m"]
        x = l_ce / p.l_opt - 1.0
        on = x > 0
        xe = np.where(on, x, 0.0)
        den = np.exp(k) - 1.0
        e = np.exp(k * xe / e0)
        f = np.where(on, p.f_max * (e - 1.0) / den, 0.0)
        df = np.where(on, p.f_max * (k / e0) * e / den / p.l_opt, 0.0)
        return f, df

    def see(self, l_see):
        p = self.p
        e0 = self.c["eps0_t"]
        ktoe, ftoe = self.c["k_toe"], self.c["f_toe"]
        etoe = self.c["eps_toe_factor"] * e0
        klin = self.c["k_lin_factor"] / e0
        ls = _safe_slack(p.l_slack)
        eps = (l_see - ls) / ls
        toe = ftoe / (np.exp(ktoe) - 1.0)
        et = np.clip(eps, 0.0, etoe)
        f_toe = toe * (np.exp(ktoe * et / etoe) - 1.0)
        df_toe = toe * ktoe / etoe * np.exp(ktoe * et / etoe)
        f = np.where(eps <= 0, 0.0, np.where(eps <= etoe, f_toe, klin * (eps - etoe) + ftoe))
        df = np.where(eps <= 0, 0.0, np.where(eps <= etoe, df_toe, klin))
        tendon = self.has_tendon()
        return (np.where(tendon, p.f_max * f, 0.0), np.where(tendon, p.f_max * df / ls, 0.0))

    def see_length(self, force):
        p, e0 = self.p, self.c["eps0_t"]
        ktoe, ftoe = self.c["k_toe"], self.c["f_toe"]
        etoe = self.c["eps_toe_factor"] * e0
        klin = self.c["k_lin_factor"] / e0
        fn = np.maximum(force, 0.0) / p.f_max
        eps_toe = etoe / ktoe * np.log1p(np.minimum(fn, ftoe) * (np.exp(ktoe) - 1.0) / ftoe)
        eps = np.where(fn <= ftoe, eps_toe, etoe + (fn - ftoe) / klin)
        return _safe_slack(p.l_slack) * (1.0 + eps)


class McLean2003(HillModel):
    name = "mclean"

    def ce(self, l_ce):
        p, w, fmin = self.p, self.c["w"], self.c["f_min_N"]
        u = (l_ce - p.l_opt) / (w * p.l_opt)
        raw = p.f_max * (1.0 - u * u)
        f = np.maximum(fmin, raw)
        df = np.where(raw > fmin, p.f_max * (-2.0 * u) / (w * p.l_opt), 0.0)
        return f, df

    def pee(self, l_ce):
        p, w = self.p, self.c["w"]
        slack = self.c["pee_slack"] * p.l_opt
        k = p.f_max / (w * p.l_opt) ** 2
        dx = np.maximum(l_ce - slack, 0.0)
        return k * dx * dx, 2.0 * k * dx

    def see(self, l_see):
        p, eiso = self.p, self.c["eps_iso"]
        ls = _safe_slack(p.l_slack)
        k = p.f_max / (eiso * ls) ** 2
        dx = np.maximum(l_see - ls, 0.0)
        tendon = self.has_tendon()
        return np.where(tendon, k * dx * dx, 0.0), np.where(tendon, 2.0 * k * dx, 0.0)

    def see_length(self, force):
        p, eiso = self.p, self.c["eps_iso"]
        ls = _safe_slack(p.l_slack)
        k = p.f_max / (eiso * ls) ** 2
        return ls + np.sqrt(np.maximum(force, 0.0) / k)


class Geyer2003(HillModel):
    name = "geyer"

    def ce(self, l_ce):
        p, w, c = self.p, self.c["w"], np.log(self.c["c_remaining"])
        u = (l_ce / p.l_opt - 1.0) / w
        f = p.f_max * np.exp(c * np.abs(u) ** 3)
        return f, f * c * 3.0 * u * np.abs(u) / (w * p.l_opt)

    def pee(self, l_ce):
        p, w = self.p, self.c["w_pee"]
        u = np.maximum(l_ce / p.l_opt - 1.0, 0.0) / w
        return p.f_max * u * u, p.f_max * 2.0 * u / (w * p.l_opt)

    def see(self, l_see):
        p, er = self.p, self.c["eps_ref"]
        ls = _safe_slack(p.l_slack)
        u = np.maximum((l_see - ls) / ls, 0.0) / er
        tendon = self.has_tendon()
        return (np.where(tendon, p.f_max * u * u, 0.0),
                np.where(tendon, p.f_max * 2.0 * u / (er * ls), 0.0))

    def see_length(self, force):
        p, er = self.p, self.c["eps_ref"]
        ls = _safe_slack(p.l_slack)
        return ls * (1.0 + er * np.sqrt(np.maximum(force, 0.0) / p.f_max))


class Haeufle2014(HillModel):
    name = "haeufle"

    def ce(self, l_ce):
        p, c = self.p, self.c
        x = l_ce / p.l_opt - 1.0
        asc = x < 0
        dw = np.where(asc, c["dW_asc"], c["dW_des"])
        nu = np.where(asc, c["nu_ce_asc"], c["nu_ce_des"])
        u = np.abs(x / dw)
        f = p.f_max * np.exp(-(u ** nu))
        # d/dl of -|x/dw|^nu = -nu |x/dw|^(nu-1) sign(x) / (dw l_opt)
        df = f * (-nu * np.where(u > 0, u ** (nu - 1.0), 0.0) * np.sign(x) / (dw * p.l_opt))
        return f, df

    def pee(self, l_ce):
        p, c = self.p, self.c
        l0 = c["L_pee0"] * p.l_opt
        nu = c["nu_pee"]
        k = c["F_pee"] * p.f_max / (p.l_opt * (c["dW_des"] + 1.0 - c["L_pee0"])) ** nu
        dx = np.maximum(l_ce - l0, 0.0)
        return k * dx ** nu, nu * k * dx ** (nu - 1.0)

    def see(self, l_see):
        p, c = self.p, self.c
        ls = _safe_slack(p.l_slack)
        unll, ul = c["dU_see_nll"], c["dU_see_l"]
        df0 = c["dF_see0_rel"] * p.f_max
        l_nll = (1.0 + unll) * ls
        nu = unll / ul
        k_nll = df0 / (unll * ls) ** nu
        k_lin = df0 / (ul * ls)
        dx = np.clip(l_see - ls, 0.0, None)
        dxn = np.minimum(dx, unll * ls)
        f = np.where(l_see < ls, 0.0,
                     np.where(l_see < l_nll, k_nll * dxn ** nu, df0 + k_lin * (l_see - l_nll)))
        df = np.where(l_see < ls, 0.0,
                      np.where(l_see < l_nll, nu * k_nll * dxn ** (nu - 1.0), k_lin))
        tendon = self.has_tendon()
        return np.where(tendon, f, 0.0), np.where(tendon, df, 0.0)

    def see_length(self, force):
        p, c = self.p, self.c
        ls = _safe_slack(p.l_slack)
        unll, ul = c["dU_see_nll"], c["dU_see_l"]
        df0 = c["dF_see0_rel"] * p.f_max
        nu = unll / ul
        k_nll = df0 / (unll * ls) ** nu
        k_lin = df0 / (ul * ls)
        f = np.maximum(force, 0.0)
        toe = ls + (np.minimum(f, df0) / k_nll) ** (1.0 / nu)
        return np.where(f <= df0, toe, (1.0 + unll) * ls + (f - df0) / k_lin)


_CLASSES = {cls.name: cls for cls in (Haeufle2014, Thelen2003, McLean2003, Geyer2003)}


def make_model(name: str, muscles: MuscleParams, constants: dict) -> HillModel:
    try:
        cls = _CLASSES[name]
    except KeyError:
        raise ValueError(f"unknown muscle model {name!r}; choose from {', '.join(MODELS)}") from None
    return cls(muscles, {k: v for k, v in constants.items() if k != "source"})
