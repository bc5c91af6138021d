"""End to end: the magnification stage on a small demo cohort, in a copy of the workflow."""

from __future__ import annotations

import pytest

from conftest import figure_file, planned_rules, run_snakemake
from rtsa.magnification import targets as MAG

pytestmark = pytest.mark.workflow
FIGURES = [figure_file("fig71_magnification_histogram", "pdf"), figure_file("fig72_magnification_regression")]


@pytest.fixture(scope="module")
def small_run(tmp_path_factory, request):
    import copy

    import yaml

    from conftest import ROOT, copy_workflow

    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    cfg = copy.deepcopy(cfg)
    cfg["demo"]["magnification"].update(n_images=14, n_independent_images=5, n_independent_observers=3)
    wd = copy_workflow(tmp_path_factory.mktemp("magnification") / "wf", cfg)
    targets = [MAG.STATISTICS, MAG.ICC, MAG.VALIDATION, MAG.EXCLUSIONS, *FIGURES]
    run_snakemake(wd, *targets)
    return wd


def test_outputs_and_logs_exist(small_run):
    for rel in ("logs/magnification/measure.log", "benchmarks/magnification/measure.tsv", *FIGURES):
        assert (small_run / rel).stat().st_size > 0, rel


def test_exclusions_are_recorded_with_reasons(small_run):
    excl = MAG.EXCLUSIONS.under(small_run).read(keep_default_na=False)
    whole = excl[excl.observer == ""]
    assert len(whole) == 4  # 3 rotation flags + 1 file without pixel spacing
    assert whole.reason.str.contains("flagged in the sheet").sum() == 3
    assert whole.reason.str.contains("missing DICOM tag").sum() == 1
    cohort = MAG.COHORT.under(small_run).read()
    assert len(cohort) == 10


def test_measured_magnification_recovers_the_truth(small_run):
    val = MAG.VALIDATION.under(small_run).read()
    summary = val[val.row != "reading"]
    assert (summary.mae_pct < 0.3).all()
    assert (summary.max_abs_error_pct < 1.0).all()


def test_icc_and_statistics_tables(small_run):
    icc = MAG.ICC.under(small_run).read()
    assert icc.n_targets.iloc[0] == 5 and icc.n_raters.iloc[0] == 3
    assert icc.icc.iloc[0] > 0.9
    stats = MAG.STATISTICS.under(small_run).read()
    assert {"welch_t_sex", "shapiro_wilk", "pearson_weight"} <= set(stats.name)
    assert stats.sentence.notna().all()


def test_second_run_has_nothing_to_do(small_run):
    proc = run_snakemake(small_run, "-n", MAG.STATISTICS)
    assert "Nothing to be done" in proc.stdout + proc.stderr


def test_a_setting_re_runs_only_the_jobs_that_use_it_and_key_order_re_runs_nothing(small_run):
    import copy

    import yaml

    original = (small_run / "config" / "config.yaml").read_text()
    cfg = yaml.safe_load(original)
    targets = [MAG.STATISTICS, MAG.ICC, MAG.VALIDATION, MAG.EXCLUSIONS, *FIGURES]
    try:
        assert planned_rules(small_run, cfg, targets) == set()  # the run is complete
        icc_only = copy.deepcopy(cfg)
        icc_only["magnification"]["icc_include_main_observer"] = not cfg["magnification"]["icc_include_main_observer"]
        # the ICC alone: not the reader, the measurement, the statistics or the figures (none reads icc.tsv)
        assert planned_rules(small_run, icc_only, targets) == {"magnification_icc"}
        reordered = copy.deepcopy(cfg)
        m = reordered["magnification"]
        m["autoread"] = dict(reversed(list(m["autoread"].items())))
        reordered["magnification"] = dict(reversed(list(m.items())))
        assert list(reordered["magnification"]) != list(cfg["magnification"])
        assert planned_rules(small_run, reordered, targets) == set()
    finally:
        (small_run / "config" / "config.yaml").write_text(original)
