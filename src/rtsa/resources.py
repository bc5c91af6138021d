"""Compute resources of the workflow's jobs, for a scheduler (SLURM) to pack them.

Every rule declares ``threads``, ``resources: mem_mb`` (MB) and ``runtime`` (minutes), and,
where the scheduler needs them, ``priority`` and ``group``; the rule files take every value from
here: the fixed ones as named tiers (:data:`MEM_SMALL_MB` ..., :data:`RUNTIME_SHORT_MIN` ...), those
of the jobs that run the geometry method on one shoulder's CT series as functions of the job
(:func:`geometry_mem`, :func:`geometry_runtime`: they scale with the size of that series), the
priorities (:data:`PRIORITY_CRITICAL_PATH` ...), the groups (:data:`GROUP_SHOULDER` ...) and the
job layouts (how many jobs a stage's items are spread over: :data:`SENSITIVITY_JOBS_PER_SHOULDER`,
:data:`GRID_GEOMETRY_JOBS`, :func:`sensitivity_parts`). All come from measurement
(docs/cluster.md): ``max_rss`` and wall time ``s`` of the benchmark files of a demo run, with
headroom:

* memory: ``1.5 x max_rss + 450 MB``, up to a multiple of 256 MB. The 450 MB are the two
  Snakemake processes that a SLURM job runs around the rule's own process (the executor's job
  step and the job itself, about 200 MB each), which share the job's memory limit;
* wall time: three times the measured time (the demo run shared two cores with other jobs),
  at least 2 minutes, in whole minutes.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

from rtsa.geometry import targets as geometry_targets

#: MB a SLURM job needs besides the rule's own process (two Snakemake processes)
JOB_OVERHEAD_MB = 450
#: memory headroom over the measured maximum resident set size
MEM_FACTOR = 1.5
#: wall-time headroom over the measured time, and the least wall time asked for
TIME_FACTOR = 3.0
MIN_RUNTIME_MIN = 2

# The geometry method on one shoulder (geometry_shoulder, geometry_search_check,
# verification_shoulder, sensitivity_cells, sensitivity_cache_check) grows with the CT series it
# reads (the volume, its bone mask, the raw mesh before it is reduced to a fixed node count).
# Measured on the demo's G02 written at three CT resolutions (docs/cluster.md): the search
# check's max_rss 280, 437 and 713 MB at 1.4, 10.5 and 34.4 MB of CT (13 MB per MB); the
# shoulder job's time 11.8, 10.1 and 41.7 s (about 1 s per MB).
GEOMETRY_BASE_RSS_MB = 280.0
GEOMETRY_RSS_PER_CT_MB = 13.0
GEOMETRY_S_PER_CT_MB = 1.0

# measured seconds (the slowest job of the demo run) of the jobs scaled below
GEOMETRY_SHOULDER_S = 15.5
GEOMETRY_SEARCH_CHECK_S = 27.9
VERIFICATION_SHOULDER_S = 10.8
#: centring_shoulder: seconds per film version (one shoulder regenerated and measured; slowest demo job 25.5 s for 6)
CENTRING_VERSION_S = 4.3
#: sensitivity_cells: seconds per grid value of each analysis (slowest shoulder / grid length);
#: rotation x 0.64 since its cells share their views' contour fits (in-process CPU of the three
#: drawn shoulders 64.8 -> 41.6 s, docs/performance.md)
SENSITIVITY_CELLS_S_PER_VALUE = {
    "rotation": 74.1 * 0.64 / 9,
    "magnification": 30.9 / 8,
    "ratio": 15.9 / 12,
    "sphere_area": 67.0 / 12,
    "nodes": 33.1 / 6,
    "resection": 29.0 / 6,  # on demand (not in `all`): measured on the demo, 2 cores shared
}
#: the msk and surgery stages' jobs that each run several exports or solves: the slowest job of the
#: one-per-item layout they replace (docs/cluster.md), per item: a (state, trial) geometry export,
#: a (state, trial, muscle model) joint load, a row of the safe-zone grid (start-up included, so
#: an overestimate)
MSK_GEOMETRY_S = 3.8
MSK_LOAD_S = 7.6
GRID_ROW_S = 10.7
#: figures_<stage>: seconds per figure drawn (a one-figure job took 2.2 s in the demo run, mostly start-up)
FIGURE_S = 2.2
#: sensitivity_cache_check (on demand, not in the demo run): the first shoulder's ratio and nodes
#: analyses without the scan cache, estimated as three times their cached cells, and its rotation
#: analysis without the shared fits (as it was before they were shared)
SENSITIVITY_CACHE_CHECK_S = 3 * (15.9 + 33.1) + 74.1


def mem_mb(max_rss_mb: float) -> int:
    """The memory to ask for a job whose process was measured at ``max_rss_mb``."""
    need = MEM_FACTOR * max_rss_mb + JOB_OVERHEAD_MB
    return int(math.ceil(need / 256.0) * 256)


def runtime_min(seconds: float) -> int:
    """The wall time (minutes) to ask for a job measured at ``seconds``."""
    return max(MIN_RUNTIME_MIN, int(math.ceil(TIME_FACTOR * seconds / 60.0)))


def folder_mb(path) -> float:
    """Size of a file, or of every file below a folder, in MB (0 when it does not exist yet:
    Snakemake evaluates resources again once a job's input is there)."""
    path = Path(path)
    if path.is_file():
        return path.stat().st_size / 1e6
    total = 0
    for root, _dirs, files in os.walk(path):
        for name in files:
            try:
                total += os.path.getsize(os.path.join(root, name))
            except OSError:
                pass
    return total / 1e6


def _ct_column(sheet) -> dict[str, str]:
    try:
        return {sid: r["ct"] for sid, r in geometry_targets.sheet_rows(sheet).items()}
    except FileNotFoundError:
        return {}


def ct_of(sheet, shoulder: str) -> str:
    """The CT series folder of one shoulder in the checked geometry sheet ("" when unknown)."""
    return _ct_column(sheet).get(shoulder, "")


def largest_ct(sheet) -> str:
    """The largest CT series of the checked geometry sheet ("" when unknown)."""
    cts = [c for c in _ct_column(sheet).values() if c]
    return max(cts, key=folder_mb) if cts else ""


def geometry_mem_mb(ct) -> int:
    """Memory of a job that runs the geometry method on the CT series ``ct``."""
    ct_mb = folder_mb(ct) if ct else 0.0
    return mem_mb(GEOMETRY_BASE_RSS_MB + GEOMETRY_RSS_PER_CT_MB * ct_mb)


def geometry_runtime_min(ct, demo_s: float) -> int:
    """Wall time of a job measured at ``demo_s`` on the demo's CT series, on the series ``ct``."""
    ct_mb = folder_mb(ct) if ct else 0.0
    return runtime_min(demo_s + GEOMETRY_S_PER_CT_MB * ct_mb)


def sensitivity_cells_s(analysis: str, n_values: int) -> float:
    """Measured time of one shoulder's cells of ``analysis`` scaled to a grid of ``n_values``."""
    return SENSITIVITY_CELLS_S_PER_VALUE[analysis] * n_values


# --------------------------------------------------------------------------- tiers of the fixed-size jobs
# A rule whose job does not grow with its input asks for one of these (the least tier above
# mem_mb(max_rss) / runtime_min(s) of its measured job, docs/cluster.md).
#: table jobs that read and write a few small tables
MEM_SMALL_MB = 768
#: table jobs with the statistics or the OpenSim model loaded, the msk jobs, the draws
MEM_MEDIUM_MB = 1024
#: jobs holding images: the automatic reading, the geometry demo, the figure jobs
MEM_LARGE_MB = 1536
#: the document, the centring analysis's regenerated shoulders, OpenSim's own solver
MEM_XLARGE_MB = 2048
#: most jobs: the least wall time asked for
RUNTIME_SHORT_MIN = MIN_RUNTIME_MIN
#: the automatic reading of full-size images, the document
RUNTIME_MEDIUM_MIN = 5
#: the demo's whole radiographs: drawing, rendering and encoding 98 films of 2667 x 1945
RUNTIME_DEMO_FILMS_MIN = 8
#: the muscle models' feasibility study (on demand)
RUNTIME_FEASIBILITY_MIN = 6
#: OpenSim's StaticOptimization and JointReaction (on demand)
RUNTIME_OPENSIM_MIN = 60


# --------------------------------------------------------------------------- priorities
# The scheduler starts the ready job of the highest priority first (docs/performance.md). The RTSA
# stage waits for the cohort means (surgery_states reads the cohort statistics), so every job on
# the path from the shoulders to it and the RTSA stage's own long jobs go first; the sensitivity
# cells, the longest jobs of a run, next, before the figure and table jobs, so that the short jobs
# fill the cores at the end; of the figure jobs the longest (the gallery, the stage jobs of many
# figures) first, so that the short ones fill the other core instead of one of them running last.
#: on the path to the cohort means and the RTSA stage
PRIORITY_CRITICAL_PATH = 10
#: the longest jobs off that path (the sensitivity cells)
PRIORITY_LONG_JOBS = 5
#: the longest figure jobs
PRIORITY_LONG_FIGURES = 1
#: every other job (Snakemake's default)
PRIORITY_DEFAULT = 0
#: a figures_<stage> job of at least this many figures is one of the longest figure jobs
FIGURE_JOB_FIRST = 10


def figure_job_priority(n_figures: int) -> int:
    """The priority of a stage's figure job that draws ``n_figures`` figures."""
    return PRIORITY_LONG_FIGURES if n_figures >= FIGURE_JOB_FIRST else PRIORITY_DEFAULT


# --------------------------------------------------------------------------- groups (SLURM)
# Small jobs of one kind run together in one cluster job (profiles/slurm/config.yaml gives each
# group its components; docs/cluster.md). A job behind a checkpoint is never grouped (Snakemake 9:
# a grouped job whose input waits on a checkpoint is not registered with its group when the
# checkpoint re-plans the DAG).
#: the per-shoulder geometry jobs
GROUP_SHOULDER = "shoulder"
#: the muscle-path exports and joint-load solves of the msk and surgery stages
GROUP_MSK = "msk"
#: the safe-zone grid's geometry jobs
GROUP_GRID = "grid"
#: the figure jobs of the stages
GROUP_FIGURES = "figures"


# --------------------------------------------------------------------------- job layouts
#: jobs each drawn shoulder's sensitivity analyses are spread over (:func:`sensitivity_parts`): a
#: job layout, not a setting of the analyses (docs/performance.md)
SENSITIVITY_JOBS_PER_SHOULDER = 2
#: the document's threads: the figures' embedded copies in 2 processes, beside the page, the
#: provenance and the PDF (rtsa.report.document.ImageCopies)
REPORT_THREADS = 2
#: jobs the safe-zone grid's geometry is spread over (rows dealt out in order, the reference with
#: the last; rtsa.surgery.targets.grid_geometry_parts): a job layout, not a setting of the
#: analysis. Each grid row takes ~2.5 s of CPU (18 exports of ~0.13 s), a job's start-up ~1.3 s;
#: two jobs keep two cores busy (docs/performance.md)
GRID_GEOMETRY_JOBS = 2


def sensitivity_parts(analyses, grids, n: int) -> list[list[str]]:
    """``analyses`` in at most ``n`` non-empty parts of about equal measured time (the longest
    first onto the least loaded part, :func:`sensitivity_cells_s` of each analysis's grid in
    ``grids``), each part in the order of ``analyses``."""
    analyses = list(analyses)
    load = [[0.0, []] for _ in range(max(1, min(n, len(analyses))))]
    cost = {a: sensitivity_cells_s(a, len(grids[a])) for a in analyses}
    for a in sorted(analyses, key=lambda a: -cost[a]):
        part = min(load, key=lambda p: p[0])
        part[0] += cost[a]
        part[1].append(a)
    return [[a for a in analyses if a in p[1]] for p in load if p[1]] or [[]]


# --------------------------------------------------------------------------- resources of one shoulder's job
# The jobs that run the geometry method on one shoulder (rtsa.geometry) ask for memory and wall
# time by the size of its CT series; Snakemake calls these functions with the job's wildcards and
# input once they are known (before the checked sheet exists, the demo's size is assumed).
def ct_input(wildcards, input) -> str:
    """The CT series among a job's inputs (``ct``; "" while the checked sheet that names it is not
    written: a plan made before the geometry_sheet checkpoint)."""
    return input.get("ct", "")


def sheet_ct(wildcards, input) -> str:
    """The CT series of the job's ``{shoulder}`` in its checked-sheet input (``sheet``)."""
    return ct_of(input.sheet, wildcards.shoulder)


def largest_sheet_ct(wildcards, input) -> str:
    """The largest CT series of the job's checked-sheet input (``sheet``)."""
    return largest_ct(input.sheet)


def geometry_mem(ct):
    """The ``mem_mb`` of a geometry job whose CT series ``ct(wildcards, input)`` gives
    (:func:`ct_input`, :func:`sheet_ct`, :func:`largest_sheet_ct`)."""
    def mem_mb(wildcards, input):
        return geometry_mem_mb(ct(wildcards, input))
    return mem_mb


def geometry_runtime(ct, seconds: float):
    """The ``runtime`` of a geometry job measured at ``seconds`` on the demo, on the CT series
    ``ct(wildcards, input)`` gives."""
    def runtime(wildcards, input):
        return geometry_runtime_min(ct(wildcards, input), seconds)
    return runtime


def figures_runtime(wildcards, input) -> int:
    """The ``runtime`` of a job that draws one figure per input file (the per-shoulder gallery)."""
    return runtime_min(FIGURE_S * len(input))


def centring_shoulder_runtime_min(n_grid: int) -> int:
    """The wall time of one shoulder's centring analysis: its films regenerated and measured for
    the default and each of the ``n_grid`` centring differences, the point-source versions also
    with the corrected refit."""
    return runtime_min(CENTRING_VERSION_S * (1 + 2 * n_grid))


def sensitivity_cells_runtime(analyses, grids):
    """The ``runtime`` of a sensitivity cells job of ``analyses`` (a list, or None: the job's
    ``{analysis}``) with the values of ``grids``, on its shoulder's CT series."""
    def runtime(wildcards, input):
        names = analyses if analyses is not None else [wildcards.analysis]
        seconds = sum(sensitivity_cells_s(a, len(grids[a])) for a in names)
        return geometry_runtime_min(sheet_ct(wildcards, input), seconds)
    return runtime
