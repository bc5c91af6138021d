"""Shared fixtures: the project root, the repository config (the single source of every setting)
and objects built from it, and a copy of the workflow in a temporary folder for end-to-end runs
(so tests never touch the checkout's results/)."""

from __future__ import annotations

import copy
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


# Observed range of the magnification study (thesis 5.1) [%]: the geometry scan range when
# config geometry.magnification_range_pct is empty and no statistics table is at hand.
PUBLISHED_MAGNIFICATION_RANGE_PCT = (5.74, 20.31)


def project_config() -> dict:
    """A fresh copy of config/config.yaml as a dict (every key the code reads is in it)."""
    return copy.deepcopy(yaml.safe_load((ROOT / "config" / "config.yaml").read_text()))


@pytest.fixture()
def repo_config() -> dict:
    """A fresh copy of config/config.yaml as a dict."""
    return project_config()


def geometry_settings(**override):
    """``GeometrySettings`` of config/config.yaml's ``geometry`` section, built as the geometry
    rule builds them (``settings_from_config``), with ``override`` applied; the empty
    magnification range of the config is :data:`PUBLISHED_MAGNIFICATION_RANGE_PCT` unless given."""
    from rtsa.geometry.pipeline import settings_from_config

    override.setdefault("magnification_range_pct", PUBLISHED_MAGNIFICATION_RANGE_PCT)
    return settings_from_config(project_config()["geometry"], **override)


def geometry_config(**override) -> dict:
    """config/config.yaml's ``geometry`` section with ``override`` (e.g. for ``geometry_run``)."""
    return {**project_config()["geometry"], **override}


def geometry_run_kw() -> dict:
    """``run_shoulder``'s reader arguments as the geometry rule passes them from the config."""
    cfg = project_config()
    return {"threshold_hu": cfg["geometry"]["bone_threshold_hu"],
            "radiograph_kw": {k: cfg["magnification"][k] for k in ("spacing_tag", "spacing_fallback",
                                                                     "device_correction")}}


def measure_study_kw() -> dict:
    """``measure_study``'s keywords as the magnification rule passes them from the config."""
    m = project_config()["magnification"]
    return {k: m[k] for k in ("true_diameter_mm", "spacing_tag", "spacing_fallback", "device_correction",
                              "min_points_per_edge", "max_edge_angle_deg")}


def solver_options(**override):
    """``SolverOptions`` of config/config.yaml's ``msk.solver`` (as ``solve_load`` builds them)."""
    from rtsa.msk.solver import SolverOptions

    msk = project_config()["msk"]
    kw = {"equilibrium_coordinates": list(msk["equilibrium_coordinates"]), "arm_bodies": list(msk["arm_bodies"])}
    kw.update(override)
    return SolverOptions.from_config(msk["solver"], **kw)


def copy_workflow(dest: Path, config: dict | None = None) -> Path:
    """Copy Snakefile, config/ and workflow/ to ``dest``; optionally overwrite the config.

    Relative data paths in the config (e.g. ``../shared/msk``) are made absolute against the
    checkout so that the copy finds the same inputs.
    """
    dest.mkdir(parents=True, exist_ok=True)
    if config is None:
        config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    config = copy.deepcopy(config)
    _absolute_data_paths(config.get("data", {}))
    shutil.copy2(ROOT / "Snakefile", dest / "Snakefile")
    for sub in ("config", "workflow"):
        shutil.copytree(ROOT / sub, dest / sub, dirs_exist_ok=True)
    (dest / "config" / "config.yaml").write_text(yaml.safe_dump(config, sort_keys=False))
    return dest


def write_config(workdir: Path, config: dict) -> Path:
    """Write ``config`` as the copy's config/config.yaml (data paths made absolute as above)."""
    config = copy.deepcopy(config)
    _absolute_data_paths(config.get("data", {}))
    path = workdir / "config" / "config.yaml"
    path.write_text(yaml.safe_dump(config, sort_keys=False))
    return path


def _absolute_data_paths(node) -> None:
    for key, value in list(node.items()):
        if isinstance(value, dict):
            _absolute_data_paths(value)
        elif isinstance(value, str) and value and not Path(value).is_absolute() and (ROOT / value).exists():
            node[key] = str((ROOT / value).resolve())


def run_snakemake(workdir: Path, *args: str, check: bool = True) -> subprocess.CompletedProcess:
    """Run the pinned snakemake in ``workdir``; on failure show its output in the assertion."""
    proc = subprocess.run(
        [SNAKEMAKE, "--cores", "2", *args, "--quiet", "rules"],
        cwd=workdir,
        capture_output=True,
        text=True,
    )
    if check and proc.returncode != 0:
        raise AssertionError(f"snakemake {' '.join(args)} failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}")
    return proc


@pytest.fixture()
def workflow_copy(tmp_path):
    """Factory: ``workflow_copy(config)`` returns a folder holding a runnable copy of the workflow."""

    def make(config: dict | None = None, name: str = "wf") -> Path:
        return copy_workflow(tmp_path / name, config)

    return make
