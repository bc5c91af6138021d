"""End to end: the coverage of the reported uncertainty intervals on the whole demo cohort,
within the tolerance docs/uncertainty.md "Coverage on the demo" states.

The demo geometry is built here (no other test builds the whole 32-shoulder cohort with its
OpenSim anatomy), with the configuration as committed except the number of draws: 5 draws per
shoulder instead of 20; the coverage factor accounts for them: the draws' SD then has 4 degrees of
freedom (Welch-Satterthwaite, uncertainty.coverage_factor). Marked `validation`: not in the default
`pytest` run (the suite's 15-minute budget), run by `pytest -m validation` and by CI after the suite.

Cost (docs/uncertainty.md "Coverage on the demo"): 571 CPU s (user + sys of `time pytest` on this
file, the shared 2-core machine at a load of 6-7: 21 min wall), about 5 min wall on 2 idle cores."""

from __future__ import annotations

import pytest

from conftest import copy_workflow, load_config, run_snakemake
from rtsa.geometry import targets as GEO
from rtsa.uncertainty import summary
from rtsa.uncertainty import targets as UNC

pytestmark = [pytest.mark.workflow, pytest.mark.validation]

DRAWS = 5


@pytest.fixture(scope="module")
def demo_run(tmp_path_factory):
    cfg = load_config()
    assert cfg["demo"]["geometry"]["only_shoulders"] == [] and cfg["demo"]["geometry"]["anatomy"] == "opensim"
    cfg["uncertainty"]["draws"] = DRAWS
    wd = copy_workflow(tmp_path_factory.mktemp("uncertainty") / "wf", cfg)
    run_snakemake(wd, UNC.COVERAGE, UNC.COHORT)
    return wd, cfg


def test_reported_intervals_cover_the_demo_truth_within_the_binomial_tolerance(demo_run):
    """Each component's reported interval (value +- k total SD, the GUM coverage factor) holds the
    demo's true value in a number of shoulders whose Clopper-Pearson 95 % interval holds the
    nominal 0.95: with 32 shoulders, 28 or more (summary.coverage_check)."""
    wd, cfg = demo_run
    unc = cfg["uncertainty"]
    assert unc["coverage_factor"] == "welch_satterthwaite" and unc["method_error"] == "virtual_surgery"
    cov = UNC.COVERAGE.under(wd).read()
    cohort = UNC.COHORT.under(wd).read()
    n = len(cohort)
    assert n == len(GEO.COHORT.under(wd).read())
    reported = cov[cov["interval"] == "normal_with_method"].set_index("component")
    assert sorted(reported.index) == sorted(unc["components"])
    for c, row in reported.iterrows():
        assert row["n_shoulders"] == n, (c, row.to_dict())
        assert summary.coverage_check(int(row["covered"]), n, unc["level"], unc["level"]), \
            f"{c}: {row['covered']} of {n} covered, Clopper-Pearson {row['ci_low']:.3f}-{row['ci_high']:.3f}"
        assert bool(row["nominal_in_ci"])


def test_the_coverage_factor_accounts_for_the_few_draws(demo_run):
    """With 5 draws and a method term from 5 virtual surgeries, nu_eff lies between the smaller and
    the sum of the two terms' degrees of freedom, and k is the t quantile at nu_eff (above z)."""
    from scipy import stats as sps

    wd, cfg = demo_run
    cohort = UNC.COHORT.under(wd).read()
    method = UNC.METHOD_ERROR.under(wd).read().set_index("component")
    assert cohort["draws_usable"].between(2, DRAWS).all() and cohort["draws_usable"].median() == DRAWS
    level = cfg["uncertainty"]["level"]
    for c in cfg["uncertainty"]["components"]:
        nu_m = float(method.loc[c, "dof"])
        assert nu_m == method.loc[c, "n"] >= 2  # the converged virtual surgeries
        nu_d = cohort["draws_usable"] - 1
        nu = cohort[f"{c}_nu_eff"]
        assert (nu >= nu_d.clip(upper=nu_m) - 1e-9).all() and (nu <= nu_d + nu_m + 1e-9).all()
        # (the table holds 6 significant digits)
        assert cohort[f"{c}_k"].to_numpy() == pytest.approx(sps.t.ppf(0.5 + level / 2, nu.to_numpy()), rel=1e-5)
        assert (cohort[f"{c}_k"] > sps.norm.ppf(0.5 + level / 2)).all()
