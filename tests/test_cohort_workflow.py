"""End to end: the cohort rules on a synthetic cohort table (the geometry stage's) in a copy of the workflow."""

from __future__ import annotations

import pytest
from conftest import figure_file, make_synthetic_cohort, planned_rules, run_snakemake

from rtsa.cohort import targets as COHORT

FIGS = ["fig73_cor_shift_histogram", "fig78_prolongation_by_indication", "fig81_correlation_matrix"]


@pytest.mark.workflow
def test_cohort_rules_run_on_a_cohort_table(workflow_copy, repo_config):
    repo_config["figures"]["dpi"] = 72
    wd = workflow_copy(repo_config)
    COHORT.INPUT.under(wd).write(make_synthetic_cohort())
    targets = [COHORT.STATISTICS] + [figure_file(s) for s in FIGS]
    run_snakemake(wd, *targets)
    st = COHORT.STATISTICS.under(wd).read()
    assert st.loc[st.name == "anova_surgeon", "df2"].item() == 26
    for table in (COHORT.TUKEY_INDICATION, COHORT.TUKEY_SURGEON, COHORT.CORRELATIONS):
        assert len(table.under(wd).read()) > 0
    assert (wd / "logs/cohort/statistics.log").read_text().count("Welch Two Sample t-test") == 3
    assert (wd / "benchmarks/cohort/statistics.tsv").exists()
    # with the cohort table present, `all` includes the stage's outputs
    dry = run_snakemake(wd, "-n", "all")
    assert "figures_cohort" in dry.stdout  # the stage's one figure job (Fig. 73-81)


@pytest.mark.workflow
def test_all_plans_the_cohort_stage_because_the_geometry_stage_makes_its_table(workflow_copy):
    # cohort.smk registers its outputs in `all` only when some rule produces the geometry stage's
    # cohort table (or the file exists); geometry_cohort is that rule.
    wd = workflow_copy()
    dry = run_snakemake(wd, "-n", "all").stdout
    assert "geometry_cohort" in dry
    assert "cohort_statistics" in dry and "figures_cohort" in dry


@pytest.mark.workflow
def test_a_cohort_setting_re_runs_only_the_jobs_that_use_it_and_key_order_re_runs_nothing(workflow_copy,
                                                                                             repo_config):
    """The statistics job receives config cohort without the figures' histogram bin, keys sorted
    (rtsa.cohort.targets.statistics_params); the figure jobs their style, keys sorted."""
    import copy

    repo_config["figures"]["dpi"] = 72
    wd = workflow_copy(repo_config)
    COHORT.INPUT.under(wd).write(make_synthetic_cohort())
    targets = [COHORT.STATISTICS, figure_file("fig73_cor_shift_histogram")]
    run_snakemake(wd, *targets)
    assert planned_rules(wd, repo_config, targets) == set()  # the run is complete
    binned = copy.deepcopy(repo_config)
    binned["cohort"]["histogram_bin_mm"] = 2 * repo_config["cohort"]["histogram_bin_mm"]
    assert planned_rules(wd, binned, targets) == {"figures_cohort"}  # Fig. 73's bin: not the statistics
    alpha = copy.deepcopy(repo_config)
    alpha["cohort"]["alpha"] = 0.01
    assert planned_rules(wd, alpha, targets) == {"cohort_statistics", "figures_cohort"}  # and what reads them
    icc = copy.deepcopy(repo_config)
    icc["magnification"]["icc_include_main_observer"] = not repo_config["magnification"]["icc_include_main_observer"]
    assert planned_rules(wd, icc, targets) == set()  # another stage's setting
    reordered = copy.deepcopy(repo_config)
    c = reordered["cohort"]
    c["effect_sizes"] = dict(reversed(list(c["effect_sizes"].items())))
    reordered["cohort"] = dict(reversed(list(c.items())))
    reordered["figures"] = dict(reversed(list(reordered["figures"].items())))
    assert list(reordered["cohort"]) != list(repo_config["cohort"])
    assert planned_rules(wd, reordered, targets) == set()
