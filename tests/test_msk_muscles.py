"""The four Hill-type models at points their equations fix, and the tendon equilibrium."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import load_config, project_config
from rtsa.msk import MODELS, equilibrium, muscles as mu

CONST = load_config()["msk"]["muscle_models"]
# middle deltoid of Tab. 9 and a second, different muscle (vectorised over the last axis)
P = mu.MuscleParams(["delt_M", "tri"], [2597.8, 1580.6], [0.0748, 0.0969], [0.064, 0.241],
                    np.radians([5.0, 10.0]))


def model(name):
    return mu.make_model(name, P, CONST[name])


def at(lnorm):
    return np.asarray(lnorm, float)[..., None] * P.l_opt * np.ones(2)


def tendon(strain):
    return (1.0 + np.asarray(strain, float))[..., None] * P.l_slack * np.ones(2)


@pytest.mark.parametrize("name", MODELS)
def test_ce_gives_fmax_at_optimal_length(name):
    f, df = model(name).ce(at(1.0))
    assert np.allclose(f, P.f_max)
    if name != "mclean":
        assert np.allclose(df, 0.0, atol=1e-9)


def test_thelen_points():
    m, g = model("thelen"), CONST["thelen"]["gamma"]
    assert np.allclose(m.ce(at(1 + np.sqrt(g)))[0], P.f_max * np.exp(-1))
    assert np.allclose(m.pee(at(1.0))[0], 0.0)
    assert np.allclose(m.pee(at(1 + CONST["thelen"]["eps0_m"]))[0], P.f_max)   # F_max at eps0_M
    # tendon: F_max at 4 % strain (to the 3 digits of 0.609 and 1.712), 0.33 F_max at the toe end
    assert np.allclose(m.see(tendon(0.04))[0], P.f_max, rtol=1e-3)
    e_toe = 0.609 * 0.04
    lo, hi = m.see(tendon(e_toe - 1e-9)), m.see(tendon(e_toe + 1e-9))
    assert np.allclose(lo[0], 0.33 * P.f_max, rtol=1e-6) and np.allclose(hi[0], lo[0], rtol=1e-6)
    assert np.allclose(hi[1], lo[1], rtol=2e-3)            # slopes continuous at the transition
    assert np.all(m.see(tendon(-0.01))[0] == 0)


def test_mclean_points():
    m = model("mclean")
    assert np.allclose(m.ce(at(2.0))[0], CONST["mclean"]["f_min_N"])   # floor (w = 1)
    assert np.allclose(m.ce(at(1.5))[0], 0.75 * P.f_max)
    assert np.allclose(m.pee(at(2.0))[0], P.f_max) and np.all(m.pee(at(0.9))[0] == 0)
    assert np.allclose(m.see(tendon(0.04))[0], P.f_max)                 # k_SEE = 625 F_max / l_s^2


def test_geyer_points_and_tendon_equals_mclean():
    m, w = model("geyer"), CONST["geyer"]["w"]
    assert np.allclose(m.ce(at(1 + w))[0], 0.05 * P.f_max)
    assert np.allclose(m.ce(at(1 - w))[0], 0.05 * P.f_max)
    assert np.allclose(m.pee(at(1 + w))[0], P.f_max) and np.all(m.pee(at(0.99))[0] == 0)
    assert np.allclose(m.see(tendon(0.04))[0], P.f_max)
    s = tendon(np.linspace(-0.01, 0.08, 50))
    assert np.allclose(m.see(s)[0], model("mclean").see(s)[0])           # Fig. 68: they coincide


def test_haeufle_points():
    c = CONST["haeufle"]
    m = model("haeufle")
    assert np.allclose(m.ce(at(1 + c["dW_des"]))[0], P.f_max * np.exp(-1))
    assert np.allclose(m.ce(at(1 - c["dW_asc"]))[0], P.f_max * np.exp(-1))
    assert np.all(m.pee(at(c["L_pee0"] - 1e-6))[0] == 0) and np.all(m.pee(at(c["L_pee0"] + 0.01))[0] > 0)
    assert np.allclose(m.pee(at(1 + c["dW_des"]))[0], c["F_pee"] * P.f_max)   # eq. 15
    df0 = c["dF_see0_rel"] * P.f_max
    u1 = c["dU_see_nll"]
    lo, hi = m.see(tendon(u1 - 1e-10)), m.see(tendon(u1 + 1e-10))
    assert np.allclose(lo[0], df0) and np.allclose(hi[0], df0)              # eq. 22 continuous
    assert np.allclose(lo[1], hi[1], rtol=1e-6)                             # nu_SEE makes slopes match
    assert np.allclose(m.see(tendon(u1 + c["dU_see_l"]))[0], 2 * df0)       # +dF0 over dU_l


@pytest.mark.parametrize("name", MODELS)
def test_derivatives_match_finite_differences(name):
    m = model(name)
    h = 1e-7
    for fn, lengths in ((m.ce, at(np.linspace(0.55, 1.5, 23))), (m.pee, at(np.linspace(0.97, 1.6, 23))),
                        (m.see, tendon(np.linspace(0.001, 0.07, 23)))):
        f, df = fn(lengths)
        num = (fn(lengths + h)[0] - fn(lengths - h)[0]) / (2 * h)
        assert np.allclose(df, num, rtol=1e-4, atol=1e-3 * P.f_max.max()), fn.__name__


@pytest.mark.parametrize("name", MODELS)
def test_tendon_equilibrium_and_its_activation_gradient(name):
    m = model(name)
    rng = np.random.default_rng(1)
    l_mtc = (P.l_opt + P.l_slack) * rng.uniform(0.9, 1.15, size=(7, 2))    # (frames, muscles)
    a = rng.uniform(0.0, 1.0, size=(7, 2))
    eq = equilibrium.solve(m, l_mtc, a)
    assert eq.converged.all()
    fce, _ = m.ce(eq.l_ce)
    fpe, _ = m.pee(eq.l_ce)
    fse, _ = m.see(l_mtc - eq.l_ce)
    assert np.allclose(a * fce + fpe, fse, atol=1e-6 * P.f_max.max())       # eq. 8
    assert np.allclose(eq.force, np.cos(P.pennation) * fse)
    h = 1e-6
    num = (equilibrium.solve(m, l_mtc, a + h).force - equilibrium.solve(m, l_mtc, a - h).force) / (2 * h)
    assert np.allclose(eq.dforce_da, num, rtol=1e-4, atol=1e-2)


def test_rigid_tendon_is_the_stiff_limit():
    m = model("thelen")
    l_mtc = (P.l_opt + P.l_slack)[None, :] * np.array([[1.0], [1.05]])
    a = np.full_like(l_mtc, 0.4)
    rigid = equilibrium.solve(m, l_mtc, a, rigid=True)
    assert np.allclose(rigid.l_ce, l_mtc - P.l_slack)
    stiff = mu.make_model("thelen", P, {**CONST["thelen"], "eps0_t": 1e-5})
    assert np.allclose(equilibrium.solve(stiff, l_mtc, a).force, rigid.force, rtol=1e-3)


def test_curves_table_for_the_figures():
    import pandas as pd

    from rtsa.msk.stage import force_length_curves

    tab9 = pd.DataFrame({"muscle": ["DeltoideusScapula_M"], "f_max_N": [2597.8], "l_opt_m": [0.0748],
                         "l_slack_m": [0.064], "pennation_deg": [5.0]})
    curves = project_config()["msk"]["curves"]
    c = force_length_curves(tab9, "DeltoideusScapula_M", list(MODELS), CONST, curves["l_ce_range"],
                            curves["strain_max"], points=41)
    assert set(c["element"]) == {"CE", "PEE", "total", "SEE"} and len(c) == 4 * 4 * 41
    for name in MODELS:
        d = c[(c.model == name) & (c.element != "SEE")].pivot(index="x", columns="element", values="force_N")
        assert np.allclose(d["total"], d["CE"] + d["PEE"])
        assert d["CE"].max() == pytest.approx(2597.8, rel=1e-3)


@pytest.mark.parametrize("name", MODELS)
def test_tendon_length_inverts_the_tendon_force(name):
    m = model(name)
    forces = np.linspace(0.0, 1.5, 31)[:, None] * P.f_max
    l = m.see_length(forces)
    assert np.allclose(m.see(l)[0], forces, rtol=1e-9, atol=1e-9)
