"""The figure registry (rtsa.figures.registry) is the one place a figure is declared: every
entry has a caption, a drawing function whose arguments match its inputs, its stage's one
figure job in the workflow (rule figures_<stage>) draws it, and the document places it in its
stage's chapter."""

from __future__ import annotations

import importlib
import inspect
import re

import pandas as pd
import pytest
import yaml

from rtsa.figures import registry


@pytest.fixture()
def figures(repo_config):
    return registry.figures(repo_config)


def test_numbers_and_stems_are_unique_and_follow_one_scheme(figures):
    numbers = [f.number for f in figures]
    assert numbers == sorted(set(numbers))
    assert all(re.fullmatch(r"fig\d+_[a-z0-9_]+", f.stem) for f in figures)
    # the thesis's figures of these stages: 51-55, 64-68, 71-107; beyond the thesis: 108
    # (Bland-Altman of the automatic edge reading), 109 (sensitivity to the resection), 110 (each
    # shoulder's uncertainty interval), 111 (errors against the films' centring difference), 112-114
    # (each shoulder's own RTSA on the safe-zone maps, its load ratio)
    assert set(numbers) == (set(range(51, 56)) | set(range(64, 69)) | set(range(71, 108)) | {108, 109, 110, 111}
                            | {112, 113, 114})


def test_every_figure_has_a_caption_and_a_function_taking_its_inputs(figures, root):
    for f in figures:
        assert (root / f.caption).is_file(), f.caption
        module, name = f.draw.split(":")
        fn = getattr(importlib.import_module(module), name)
        params = inspect.signature(fn).parameters
        for arg in [*f.inputs, *f.params, "stem", "style"]:
            assert arg in params, f"{f.stem}: {f.draw} takes no argument {arg!r}"
        required = [p for p, v in params.items() if v.default is inspect.Parameter.empty]
        missing = [p for p in required if p not in {*f.inputs, *f.params, "stem", "style"}]
        assert not missing, f"{f.stem}: {f.draw} needs {missing} that the registry does not give"


def test_no_caption_file_without_a_figure(figures, root):
    captions = {p.name for p in (root / "workflow" / "report").glob("fig*.rst")}
    assert captions == {f"fig{f.number}.rst" for f in figures}


def test_chapters_of_the_document_are_the_stages_of_the_figures(repo_config, root):
    spec = yaml.safe_load((root / "workflow" / "report" / "dissertation.yaml").read_text())
    chapters = {c["id"] for c in spec["chapters"]}
    assert set(registry.by_stage(registry.figures(repo_config))) <= chapters
    assert not any("figures" in c for c in spec["chapters"]), "figures are placed from the registry"


def test_stage_switches_decide_what_is_in_all(repo_config):
    on = {f.stem for f in registry.figures(repo_config) if f.enabled}
    assert "fig82_msk_load_models_abduction" in on and "fig101_safe_zone_abduction_30deg" in on
    repo_config["data"]["msk"]["model_dir"] = ""
    repo_config["sensitivity"]["analyses"] = ["ratio"]
    off = {f.stem for f in registry.figures(repo_config) if not f.enabled}
    assert {f.stem for f in registry.figures(repo_config) if f.stage in ("msk", "surgery")} <= off
    assert "fig53_sensitivity_ratio" not in off and "fig51_sensitivity_rotation" in off


def test_inputs_and_parameters_follow_the_config(repo_config):
    repo_config["msk"]["x_axis"]["abduction"] = "arm_elevation"
    repo_config["surgery"]["safe_zone"]["angles_deg"] = [45]
    figs = {f.number: f for f in registry.figures(repo_config)}
    assert figs[82].params["x_axis"] == "arm_elevation"
    assert figs[101].name == "safe_zone_abduction_45deg" and 102 not in figs
    assert figs[73].params["bin_mm"] == repo_config["cohort"]["histogram_bin_mm"]


def test_render_reads_the_tables_with_their_contracts_and_calls_the_function(tmp_path, monkeypatch):
    from rtsa.io import FLOAT, NUMBER, STR, Table

    table = tmp_path / "t.tsv"
    pd.DataFrame({"shoulder_id": ["007"], "value": [1.5]}).to_csv(table, sep="\t", index=False)
    ids = Table("t.tsv", "shoulder", {"shoulder_id": STR, "value": FLOAT})
    numbers = Table("t.tsv", "shoulder", {"shoulder_id": NUMBER, "value": FLOAT})
    seen = {}

    def draw(cohort, tables, stem, style=None, scale=1.0):
        seen.update(cohort=cohort, tables=tables, stem=stem, scale=scale)
        return [stem + ".png"]

    monkeypatch.setattr(registry, "_probe_draw", draw, raising=False)
    out = registry.render("rtsa.figures.registry:_probe_draw", {"cohort": str(table), "tables": [str(table)] * 2},
                          {"scale": 2.0}, {"cohort": ids, "tables": [numbers, ids]}, "out/fig1", None)
    assert out == ["out/fig1.png"] and seen["scale"] == 2.0
    assert seen["cohort"]["shoulder_id"].iat[0] == "007"  # identifiers stay strings (the contract says so)
    assert isinstance(seen["tables"], list) and len(seen["tables"]) == 2
    assert seen["tables"][0]["shoulder_id"].iat[0] == 7 and seen["tables"][1]["shoulder_id"].iat[0] == "007"


def test_every_input_of_a_figure_is_a_table_contract(figures):
    from rtsa.io import Table

    for f in figures:
        for name, tables in f.inputs.items():
            assert all(isinstance(t, Table) for t in (tables if isinstance(tables, list) else [tables])), (f.stem, name)
        spec = registry.job_spec(f)
        assert spec["tables"] == dict(f.inputs)  # the job reads each input with its contract


def test_duplicate_numbers_are_refused(repo_config, monkeypatch):
    extra = registry.Figure(71, "again", stage="magnification", draw="m:f", inputs={}, category="x")
    monkeypatch.setattr(registry, "_cohort", lambda cfg: [extra])
    with pytest.raises(ValueError, match="71"):
        registry.figures(repo_config)


def test_one_job_per_stage_draws_each_enabled_figure_once(repo_config):
    figs = registry.figures(repo_config)
    jobs = registry.stage_jobs(figs)
    assert set(jobs) == {f.stage for f in figs}
    drawn = [f.stem for stage_figs in jobs.values() for f in stage_figs]
    on_stages = {f.stage for f in figs if f.enabled}
    # each enabled figure once, none left out; a stage switched off altogether (e.g. the on-demand
    # uncertainty) keeps its job with all its figures, which only its own target asks for
    assert sorted(drawn) == sorted(f.stem for f in figs if f.enabled or f.stage not in on_stages)
    assert "figures_uncertainty" not in {f"figures_{f.stage}" for f in figs if f.enabled}
    assert all(f.stage == stage for stage, stage_figs in jobs.items() for f in stage_figs)
    for stage_figs in jobs.values():
        names = [registry.job_input_name(f, k) for f in stage_figs for k in f.inputs]
        assert len(names) == len(set(names))  # the figures' inputs do not collide in the job
        for f in stage_figs:
            spec = registry.job_spec(f)
            assert spec["stem"] == f.stem and set(spec["inputs"]) == set(f.inputs)
            assert set(spec["lists"]) == {k for k, v in f.inputs.items() if isinstance(v, list)}
    # a switched-off stage keeps one job for all its figures (never asked for by `all`); a partly
    # switched-off stage draws only what its analyses make
    repo_config["data"]["msk"]["model_dir"] = ""
    repo_config["sensitivity"]["analyses"] = ["ratio", "nodes"]
    jobs = registry.stage_jobs(registry.figures(repo_config))
    assert [f.stem for f in jobs["verification"]] == ["fig53_sensitivity_ratio", "fig55_sensitivity_nodes"]
    assert len(jobs["msk"]) == len([f for f in registry.figures(repo_config) if f.stage == "msk"])
    assert not any(f.enabled for f in jobs["msk"])
