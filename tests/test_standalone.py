"""The repository stands alone: a copy of its tracked files in an empty folder (nothing beside it)
plans the whole workflow and runs a small demo through the stages that read the shipped OpenSim
data; no tracked file points outside the checkout."""

from __future__ import annotations

import os
import re
import shutil
import subprocess

import pytest
import yaml

from conftest import ROOT, SNAKEMAKE, load_config
from rtsa.geometry import targets as geometry_targets
from rtsa.magnification import targets as magnification_targets
from rtsa.msk import targets as msk_targets


def _tracked_files() -> list[str]:
    try:
        out = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout: the tracked files are not known")
    return [f for f in out.decode().split("\0") if f]


def test_no_tracked_file_points_outside_the_checkout():
    pattern = re.compile(r"\.\./shared|shared[/](msk|spec)")  # written so that it does not match itself
    hits = []
    for name in _tracked_files():
        if name.split("/")[0] in ("src", "workflow", "config", "tests", "docs", "tools", "profiles", ".ci") \
                or name in ("README.md", "Snakefile"):
            path = ROOT / name
            if path.is_file() and path.suffix not in (".png", ".pdf", ".vtp"):
                text = path.read_text(errors="replace")
                hits += [f"{name}: {m.group(0)}" for m in pattern.finditer(text)]
    assert not hits, hits


def test_config_data_paths_lie_inside_the_checkout():
    msk = load_config()["data"]["msk"]
    model_dir = (ROOT / msk["model_dir"]).resolve()
    assert model_dir.is_relative_to(ROOT.resolve()), msk["model_dir"]
    assert (model_dir / msk["model_file"]).is_file()
    for trial in load_config()["msk"]["trials"]:
        assert (model_dir / msk["trial_pattern"].format(trial=trial)).is_file(), trial
    licence = (model_dir / "README.md").read_text()
    assert "CC BY 4.0" in licence and "Seth" in licence and "Belli" in licence and "Changes" in licence


@pytest.mark.workflow
def test_a_copy_in_an_empty_folder_plans_and_runs(tmp_path):
    """The tracked files (as in a fresh clone, with the working tree's content) in an empty
    folder: `snakemake -n` plans every stage, and a small demo runs through the magnification,
    geometry (the demo's real-anatomy bones from the shipped model) and joint-load stages."""
    repo = tmp_path / "empty" / "rtsa"
    for name in _tracked_files():
        source = ROOT / name
        if source.is_file():
            (repo / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, repo / name)
    assert sorted(p.name for p in (tmp_path / "empty").iterdir()) == ["rtsa"]  # nothing beside it
    env = {**os.environ, "PYTHONPATH": str(repo / "src")}

    def snakemake(*args):
        proc = subprocess.run([SNAKEMAKE, *args], cwd=repo, env=env, capture_output=True, text=True)
        assert proc.returncode == 0, f"snakemake {' '.join(args)}:\n{proc.stdout[-4000:]}\n{proc.stderr[-4000:]}"
        return proc.stdout + proc.stderr

    plan = snakemake("-n", "--quiet", "rules")
    assert "msk_load" in plan and "report" in plan and "demo_geometry" in plan
    cfg = load_config()  # a small demo, written over the copy's config (as a user edits it)
    cfg["demo"]["magnification"].update(n_images=10, n_independent_images=4, n_independent_observers=2)
    cfg["demo"]["geometry"]["only_shoulders"] = ["G02", "G04"]
    cfg["geometry"].update(rotation_increment_deg=20.0, magnification_range_pct=[5.0, 20.0],
                           magnification_step_pct=2.0, mesh_nodes=3000)
    cfg["msk"].update(trials={"abd01": "abduction", "flx01": "flexion", "shrug01": "shrug"}, models=["thelen"],
                      max_frames=3)
    (repo / "config" / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    targets = [magnification_targets.STATISTICS, geometry_targets.COHORT, msk_targets.SUMMARY]
    snakemake(*targets, "--quiet", "rules")
    for target in targets:
        assert (repo / target).stat().st_size > 0, target
    log = (repo / "logs" / "demo" / "geometry.log").read_text()
    assert "anatomy opensim" in log  # the demo's bones came from the shipped model
