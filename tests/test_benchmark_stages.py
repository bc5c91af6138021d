"""tools/benchmark_stages.py sums the benchmark files of a run per stage (docs/performance.md)."""

from __future__ import annotations

import importlib.util
import sys

import pytest
from conftest import ROOT

HEADER = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"


@pytest.fixture(scope="module")
def tool():
    spec = importlib.util.spec_from_file_location("benchmark_stages", ROOT / "tools" / "benchmark_stages.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # (dataclasses look their module up)
    spec.loader.exec_module(mod)
    return mod


def _bench(path, wall, cpu):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(HEADER + f"{wall}\t0:00:01\t1\t1\t1\t1\t0\t0\t50\t{cpu}\n")


def test_stages_are_the_first_folder_and_sums_are_per_stage(tool, tmp_path, capsys):
    b = tmp_path / "run" / "benchmarks"
    _bench(b / "geometry" / "G01.tsv", 10.0, 4.0)
    _bench(b / "geometry" / "sheet.tsv", 1.5, 1.0)
    _bench(b / "sensitivity" / "cells" / "G01.tsv", 30.0, 25.5)
    _bench(b / "figures" / "cohort.tsv", 6.0, 5.0)
    stages = tool.summarise(b)
    assert set(stages) == {"geometry", "sensitivity", "figures"}
    g = stages["geometry"]
    assert (g.jobs, g.cpu_s, g.wall_s, g.max_wall_s) == (2, 5.0, 11.5, 10.0)
    assert stages["sensitivity"].cpu_s == 25.5
    assert tool.main([str(b)]) == 0
    out = capsys.readouterr().out.splitlines()
    rows = [line for line in out if line.startswith("| ")][1:]
    assert [r.split(" | ")[0] for r in rows] == ["| geometry", "| sensitivity", "| figures", "| **total**"]
    assert rows[-1] == "| **total** | 4 | 35.5 | 47.5 | 30.0 |"


def test_two_runs_side_by_side_and_a_broken_file_is_named(tool, tmp_path, capsys):
    a, b = tmp_path / "before" / "benchmarks", tmp_path / "after" / "benchmarks"
    _bench(a / "figures" / "fig71.tsv", 3.0, 2.5)
    _bench(a / "figures" / "fig72.tsv", 3.0, 2.5)
    _bench(b / "figures" / "magnification.tsv", 4.0, 3.5)
    tool.main([str(a), str(b)])
    out = capsys.readouterr().out
    assert "jobs (before)" in out and "jobs (after)" in out
    assert "| figures | 2 | 5.0 | 6.0 | 3.0 | 1 | 3.5 | 4.0 | 4.0 |" in out
    (b / "figures" / "bad.tsv").write_text("s\tcpu_time\nx\ty\n")
    with pytest.raises(ValueError, match="bad.tsv"):
        tool.summarise(b)
