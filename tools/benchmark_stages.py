"""Sum Snakemake's benchmark files per stage: jobs, CPU seconds, wall seconds (docs/performance.md).

Usage::

    python tools/benchmark_stages.py benchmarks                  # one run
    python tools/benchmark_stages.py BEFORE/benchmarks benchmarks  # two runs side by side
    python tools/benchmark_stages.py benchmarks --top 10         # and its 10 largest jobs

Every rule writes its benchmark under ``benchmarks/<stage>/`` (the ``benchmark:`` of each rule in
workflow/rules/*.smk), so the stage of a job is the first folder of its benchmark file below the
benchmarks folder: demo, magnification, geometry, verification, sensitivity, cohort, msk, surgery,
figures (the numbered figures and the per-shoulder gallery) and report. A benchmark file holds one
row per repetition (Snakemake's ``benchmark: repeat(...)``; one here): ``s`` is the job's wall time,
``cpu_time`` the CPU seconds of the job's processes (user + system, children included).
"""

from __future__ import annotations

import argparse
import csv
from dataclasses import dataclass, field
from pathlib import Path

STAGE_ORDER = ("demo", "magnification", "geometry", "verification", "sensitivity", "cohort", "msk", "surgery",
               "figures", "report")


@dataclass
class Stage:
    jobs: int = 0
    cpu_s: float = 0.0
    wall_s: float = 0.0
    max_wall_s: float = 0.0
    files: list = field(default_factory=list)  # (cpu_s, wall_s, relative path)


def read_benchmark(path: Path) -> tuple[float, float]:
    """(CPU s, wall s) of one benchmark file (the first repetition)."""
    with path.open(newline="") as fh:
        rows = list(csv.DictReader(fh, delimiter="\t"))
    if not rows:
        raise ValueError(f"{path}: no benchmark row")
    row = rows[0]
    try:
        return float(row["cpu_time"]), float(row["s"])
    except (KeyError, ValueError) as exc:
        raise ValueError(f"{path}: no numeric columns s and cpu_time ({exc})") from exc


def stage_of(relative: Path) -> str:
    """The stage of a benchmark file: its first folder below the benchmarks folder."""
    return relative.parts[0] if len(relative.parts) > 1 else "(top level)"


def summarise(folder) -> dict[str, Stage]:
    folder = Path(folder)
    if not folder.is_dir():
        raise SystemExit(f"{folder}: not a folder")
    out: dict[str, Stage] = {}
    for path in sorted(folder.rglob("*.tsv")):
        rel = path.relative_to(folder)
        cpu, wall = read_benchmark(path)
        st = out.setdefault(stage_of(rel), Stage())
        st.jobs += 1
        st.cpu_s += cpu
        st.wall_s += wall
        st.max_wall_s = max(st.max_wall_s, wall)
        st.files.append((cpu, wall, rel.as_posix()))
    return out


def _ordered(stages) -> list[str]:
    known = [s for s in STAGE_ORDER if s in stages]
    return known + sorted(s for s in stages if s not in STAGE_ORDER)


def table(runs: dict[str, dict[str, Stage]]) -> str:
    """A markdown table: one row per stage (and the total), jobs / CPU s / wall s per run."""
    names = list(runs)
    stages = _ordered(set().union(*runs.values()))
    head = ["stage"] + [f"{col} ({n})" if len(names) > 1 else col for n in names
                        for col in ("jobs", "CPU s", "wall s", "longest job s")]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]

    def cells(st: Stage | None):
        if st is None:
            return ["0", "0.0", "0.0", "0.0"]
        return [str(st.jobs), f"{st.cpu_s:.1f}", f"{st.wall_s:.1f}", f"{st.max_wall_s:.1f}"]

    for s in stages:
        lines.append("| " + " | ".join([s] + [c for n in names for c in cells(runs[n].get(s))]) + " |")
    total = []
    for n in names:
        sts = runs[n].values()
        total += [str(sum(x.jobs for x in sts)), f"{sum(x.cpu_s for x in sts):.1f}",
                  f"{sum(x.wall_s for x in sts):.1f}", f"{max((x.max_wall_s for x in sts), default=0.0):.1f}"]
    lines.append("| **total** | " + " | ".join(total) + " |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("folders", nargs="+", type=Path, help="benchmarks folder(s) of a run (one or two to compare)")
    ap.add_argument("--top", type=int, default=0, help="also list the N jobs with the most CPU seconds per run")
    a = ap.parse_args(argv)
    runs = {}
    for i, f in enumerate(a.folders):
        name = f.parent.name or str(f)
        runs[name if name not in runs else f"{name}#{i + 1}"] = summarise(f)
    print(table(runs))
    for name, stages in runs.items() if a.top else ():
        jobs = sorted((j for st in stages.values() for j in st.files), reverse=True)[:a.top]
        print(f"\n{name}: the {len(jobs)} jobs with the most CPU seconds")
        for cpu, wall, rel in jobs:
            print(f"  {cpu:8.1f} s CPU {wall:8.1f} s wall  {rel}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
