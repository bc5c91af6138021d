"""How a Snakemake run kept its cores busy, from its log (docs/performance.md).

Usage (from the repository root)::

    python tools/schedule_timeline.py                    # the newest .snakemake/log/*.log, 2 cores
    python tools/schedule_timeline.py LOG --cores 2 --min-s 5

Prints every job that ran at least ``--min-s`` seconds (start, end, wall s, rule) and then the
stretches in which fewer than ``--cores`` jobs were running, with the jobs that ran then: on a
CPU-bound run those seconds are the cores left idle. Times are the log's, whole seconds.
"""

from __future__ import annotations

import argparse
import datetime
import re
from pathlib import Path

_STAMP = re.compile(r"\[(\w{3} \w{3} +\d+ [\d:]+ \d{4})\]")
_RULE = re.compile(r"(?:local)?rule (\S+):")
_JOBID = re.compile(r"\s+jobid: (\d+)")
_DONE = re.compile(r"Finished (?:jobid: |job )(\d+)")


def spans(lines) -> list[tuple[str, int, int]]:
    """(rule, start s, end s) of every job that started and finished in the log, from its first stamp."""
    t = t0 = None
    rule = None
    started: dict[int, tuple[str, datetime.datetime]] = {}
    out = []
    for line in lines:
        m = _STAMP.match(line)
        if m:
            t = datetime.datetime.strptime(m.group(1), "%a %b %d %H:%M:%S %Y")
            t0 = t0 or t
            continue
        m = _RULE.match(line)
        if m:
            rule = m.group(1)
            continue
        m = _JOBID.match(line)
        if m and rule is not None:
            started[int(m.group(1))] = (rule, t)
            rule = None
            continue
        m = _DONE.match(line)
        if m and int(m.group(1)) in started:
            name, ts = started.pop(int(m.group(1)))
            out.append((name, int((ts - t0).total_seconds()), int((t - t0).total_seconds())))
    return sorted(out, key=lambda s: (s[1], s[2]))


def underused(jobs, cores: int) -> list[tuple[int, int, list[str]]]:
    """Stretches (start, end, rules running) with fewer than ``cores`` jobs running."""
    if not jobs:
        return []
    end = max(b for _, _, b in jobs)
    out: list = []
    for s in range(end):
        running = sorted(r for r, a, b in jobs if a <= s < b)
        if len(running) >= cores:
            continue
        if out and out[-1][1] == s and out[-1][2] == running:
            out[-1] = (out[-1][0], s + 1, running)
        else:
            out.append((s, s + 1, running))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("log", nargs="?", help="a Snakemake log (default: the newest in .snakemake/log)")
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--min-s", type=int, default=5, help="list the jobs at least this long [s]")
    a = ap.parse_args()
    path = Path(a.log) if a.log else max(Path(".snakemake/log").glob("*.log"), key=lambda p: p.stat().st_mtime)
    jobs = spans(path.read_text().splitlines())
    print(f"{path}: {len(jobs)} jobs, {max((b for _, _, b in jobs), default=0)} s")
    for r, s, e in jobs:
        if e - s >= a.min_s:
            print(f"{s:5d} {e:5d} {e - s:4d} s  {r}")
    idle = underused(jobs, a.cores)
    print(f"seconds with fewer than {a.cores} jobs running: {sum(e - s for s, e, _ in idle)}")
    for s, e, running in idle:
        if e - s >= 2:
            print(f"{s:5d} {e:5d} {e - s:4d} s  {', '.join(running) or '(none)'}")


if __name__ == "__main__":
    main()
