"""tools/schedule_timeline.py reads a Snakemake log into job spans and finds the idle cores
(docs/performance.md)."""

from __future__ import annotations

import importlib.util
import sys

import pytest
from conftest import ROOT

LOG = """\
Building DAG of jobs...
[Wed Dec 16 13:55:33 2026]
localrule demo_geometry:
    output: results/demo/geometry
    jobid: 7
    reason: Missing output files
[Wed Dec 16 13:55:35 2026]
rule geometry_shoulder:
    input: x
    jobid: 3
    wildcards: shoulder=G01
[Wed Dec 16 13:55:40 2026]
Finished jobid: 3 (Rule: geometry_shoulder)
1 of 3 steps (33%) done
[Wed Dec 16 13:55:43 2026]
Finished jobid: 7 (Rule: demo_geometry)
[Wed Dec 16 13:55:43 2026]
localrule report:
    jobid: 0
[Wed Dec 16 13:55:53 2026]
Finished jobid: 0 (Rule: report)
"""


@pytest.fixture(scope="module")
def tool():
    spec = importlib.util.spec_from_file_location("schedule_timeline", ROOT / "tools" / "schedule_timeline.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod


def test_spans_and_idle_stretches(tool):
    jobs = tool.spans(LOG.splitlines())
    assert jobs == [("demo_geometry", 0, 10), ("geometry_shoulder", 2, 7), ("report", 10, 20)]
    idle = tool.underused(jobs, 2)
    assert idle == [(0, 2, ["demo_geometry"]), (7, 10, ["demo_geometry"]), (10, 20, ["report"])]
    assert sum(e - s for s, e, _ in idle) == 15
    assert tool.underused(jobs, 1) == []
