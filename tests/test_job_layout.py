"""The job layout of the msk and surgery stages: one joint-load job per (state, trial) for every
muscle model, one geometry and one load job for the RTSA states' full trials, the safe-zone grid's
geometry in a few jobs (docs/performance.md). Every file of the one-job-per-item layout is still
written by exactly one job, under the same name."""

from __future__ import annotations

import re
from collections import Counter

import pytest

from conftest import copy_workflow
from rtsa import resources as RES
from rtsa.msk import targets as msk_targets
from rtsa.surgery import targets as surgery_targets
from rtsa.surgery.states import fmt, grid_spec, grid_state


def _grid_files(config) -> list[str]:
    prol, lat = grid_spec(config["surgery"])
    trials = list(config["surgery"]["safe_zone"]["trials"].values())
    return ([surgery_targets.GRID_ROW.format(prol=fmt(p), lat=fmt(lt), trial=t) for p in prol for lt in lat for t in trials]
            + [surgery_targets.GRID_REFERENCE.format(trial=t) for t in trials])


@pytest.mark.parametrize("n", [1, 2, 3, 50])
def test_grid_parts_cover_every_row_once(repo_config, n):
    parts = surgery_targets.grid_geometry_parts(repo_config, n)
    rows = len(grid_spec(repo_config["surgery"])[0])
    assert len(parts) == min(n, rows)
    files = [path for part in parts for _, _, path in part]
    assert Counter(files) == Counter(_grid_files(repo_config))
    trials = list(repo_config["surgery"]["safe_zone"]["trials"].values())
    per_row = len(grid_spec(repo_config["surgery"])[1]) * len(trials)
    sizes = [sum(1 for s, _, _ in part if s != "grid_reference") // per_row for part in parts]
    assert max(sizes) - min(sizes) <= 1 and sizes == sorted(sizes, reverse=True)
    # the reference goes with the last job, and each state's trials follow one another (one poser each)
    assert [s for s, _, _ in parts[-1][-len(trials):]] == ["grid_reference"] * len(trials)
    for part in parts:
        states = [s for s, _, _ in part]
        assert all(states[i] == states[i + 1] for i in range(0, len(states), len(trials)))
        for state, trial, path in part:
            if state != "grid_reference":
                p, lt = path.split("/p")[-1].split("/l")[0], path.split("/l")[-1].split("/")[0]
                assert state == grid_state(float(p), float(lt)) and path.endswith(f"/{trial}.parquet")


def test_load_job_tables_and_models(repo_config):
    cfg = repo_config
    cfg["msk"]["models"] = ["mclean", "geyer"]
    assert msk_targets.load_models(cfg) == ["mclean", "geyer"]  # the msk stage alone
    cfg["surgery"]["model"] = "thelen"  # the comparisons need the anatomical thelen tables
    assert msk_targets.load_models(cfg, extra=surgery_targets.msk_models(cfg)) == ["mclean", "geyer", "thelen"]
    cfg["surgery"]["model"] = "geyer"
    assert msk_targets.load_models(cfg, extra=surgery_targets.msk_models(cfg)) == ["mclean", "geyer"]
    tables = msk_targets.job_load_tables(msk_targets.LOAD, [("{state}", "{trial}")], ["mclean", "geyer"])
    assert tables == [msk_targets.LOAD.format(state="{state}", model=m, trial="{trial}", mode=md)
                      for m in ("mclean", "geyer") for md in ("active", "passive")]
    assert all(t.columns == msk_targets.LOAD.columns for t in tables)  # each keeps the load tables' contract


@pytest.fixture(scope="module")
def workflow(tmp_path_factory):
    """The parsed workflow (a copy of it) and its config."""
    from snakemake.api import SnakemakeApi
    from snakemake.settings.types import OutputSettings, ResourceSettings

    wd = copy_workflow(tmp_path_factory.mktemp("layout") / "wf")
    with SnakemakeApi(OutputSettings()) as api:
        return api.workflow(resource_settings=ResourceSettings(cores=2), snakefile=wd / "Snakefile",
                            workdir=wd)._workflow


def _plain(pattern) -> str:
    """A file pattern without the wildcard constraints Snakemake writes into it."""
    return re.sub(r"\{(\w+),[^}]*\}", r"{\1}", str(pattern))


def _outputs(rule) -> list[str]:
    return [_plain(o) for o in rule.output]


def test_rules_write_every_file_of_the_item_layout(workflow):
    cfg = workflow.config
    rules = {r.name: r for r in workflow.rules}
    # msk_load: one job per (state, trial), every model and mode
    models = msk_targets.load_models(cfg, extra=surgery_targets.msk_models(cfg))
    assert sorted(_outputs(rules["msk_load"])) == sorted(
        msk_targets.LOAD.format(state="{state}", model=m, trial="{trial}", mode=md)
        for m in models for md in ("active", "passive"))
    # surgery: the one geometry and one load job write what the comparisons and figures read
    jobs = surgery_targets.full_jobs(cfg)
    assert _outputs(rules["surgery_geometry"]) == [surgery_targets.GEOMETRY.format(state=s, trial=t) for s, t in jobs]
    wanted = {f for f in surgery_targets.comparison_loads(cfg, "no_rc") + surgery_targets.comparison_loads(cfg, "rtsa")}
    wanted |= {surgery_targets.load_table(s, cfg["surgery"]["comparison_trials"]["abduction"], "active",
                                          cfg["surgery"]["model"]) for s in ("fig107_a", "fig107_b")}
    assert wanted <= set(_outputs(rules["surgery_load"]))
    assert len(_outputs(rules["surgery_load"])) == 2 * len(jobs)
    # the grid: its geometry jobs write, once each, every file the grid loads read
    grid = [r for name, r in rules.items() if name.startswith("surgery_grid_geometry_")]
    assert len(grid) == RES.GRID_GEOMETRY_JOBS
    written = Counter(f for r in grid for f in _outputs(r))
    assert set(written.values()) == {1}
    read = {_plain(f) for f in rules["surgery_grid_load"].input if "{gtrial" in str(f)}
    trials = list(cfg["surgery"]["safe_zone"]["trials"].values())
    assert {f.replace("{gtrial}", t) for f in read for t in trials} == set(written)
    for r in [rules["msk_load"], rules["surgery_geometry"], rules["surgery_load"], *grid]:
        assert r.log and r.benchmark and "runtime" in r.resources and "mem_mb" in r.resources


def test_the_path_to_the_rtsa_stage_goes_first(workflow):
    """The RTSA stage waits for the cohort statistics (surgery_states reads them): every rule on the
    path from the shoulders to it has the RTSA stage's priority, so that the scheduler does not run
    the sensitivity cells first and leave the RTSA stage and its figures alone at the end of a run."""
    rules = {r.name: r for r in workflow.rules}
    stats = {_plain(f) for f in rules["surgery_states"].input}
    assert stats & set(_outputs(rules["cohort_statistics"]))
    assert {_plain(f) for f in rules["cohort_statistics"].input} & set(_outputs(rules["geometry_cohort"]))
    path = ["geometry_shoulder", "geometry_cohort", "cohort_statistics", "surgery_states", "surgery_geometry",
            "surgery_load"]
    assert {name: rules[name].priority for name in path} == {name: rules["surgery_states"].priority for name in path}
    cells = [r for n, r in rules.items() if n.startswith("sensitivity_cells_")]
    assert cells and rules["surgery_states"].priority > max(r.priority for r in cells)
    # the sensitivity cells, the longest jobs, go before every figure job
    figures = [r for n, r in rules.items() if n.startswith("figures_") or n == "geometry_gallery"]
    assert min(r.priority for r in cells) > max(r.priority for r in figures)
