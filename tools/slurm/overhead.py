"""Per-job overhead of one Snakemake run, from its log and the jobs' benchmark files.

    python tools/slurm/overhead.py WORKDIR [SNAKEMAKE_LOG] [--jobcomp FILE]

For every job the log shows when Snakemake started it ("[date]" before its "rule"/"localrule"
block) and when it saw it finish ("Finished jobid: N"); its benchmark file (written inside the
job) holds the time the job's own work took (column s). A SLURM job's overhead is the difference:
submission, queueing, the Snakemake processes started inside the job, the wait for the next
status check. A group job counts once: from its submission to its last member's end, less the
members' work as they ran (the sum of their s over the group's width, see docs/cluster.md).
Prints one line per cluster job and the summary (median and mean overhead per cluster job,
jobs run on the submitting host). Without SNAKEMAKE_LOG the newest .snakemake/log/ file is read.

With --jobcomp (SLURM's job completion record, jobcomp/filetxt: tools/slurm/start.sh writes it
to /var/tmp/rtsa-slurm/jobcomp.log) the overhead is split into the time the job waited in the
queue for a free CPU (queue_s: the cluster was full, not an overhead of the job), the time inside
the SLURM job outside the rule's work (in_job_s: the Snakemake processes started in the job) and
the time until Snakemake saw it finish (detect_s: the status-check interval); the summary's
per-job overhead then leaves the queueing out.
"""

from __future__ import annotations

import re
import statistics
import sys
from datetime import datetime
from pathlib import Path

STAMP = re.compile(r"^\[(\w{3} \w{3} +\d+ \d\d:\d\d:\d\d \d{4})\]$")
RULE = re.compile(r"^(local)?(?:rule|checkpoint) (\S+):$")
GROUP = re.compile(r"^\[(\w{3} \w{3} +\d+ \d\d:\d\d:\d\d \d{4})\] Group job (\S+) \(jobs in lexicogr. order\):$")
JOBID = re.compile(r"^\s+jobid: (\d+)$")
BENCH = re.compile(r"^\s+benchmark: (\S+)$")
THREADS = re.compile(r"^\s+threads: (\d+)$")
SUBMITTED = re.compile(r"^Job (\S+) has been submitted with SLURM jobid (\d+)")
FINISHED = re.compile(r"^Finished jobid: (\d+)")


def parse(log: Path) -> dict:
    jobs: dict[str, dict] = {}
    groups: dict[str, dict] = {}
    now = None
    current = None
    group = None
    for line in log.read_text().splitlines():
        if m := STAMP.match(line):
            now = datetime.strptime(m.group(1), "%a %b %d %H:%M:%S %Y")
            group = None
        elif m := GROUP.match(line):
            now = datetime.strptime(m.group(1), "%a %b %d %H:%M:%S %Y")
            group = {"name": m.group(2), "start": now, "members": []}
        elif m := RULE.match(line.strip()):
            current = {"rule": m.group(2), "local": bool(m.group(1)), "start": now, "group": group}
        elif (m := JOBID.match(line)) and current is not None:
            jobs[m.group(1)] = current
            if current["group"] is not None:
                current["group"]["members"].append(m.group(1))
        elif (m := BENCH.match(line)) and current is not None:
            current["benchmark"] = m.group(1)
        elif (m := THREADS.match(line)) and current is not None:
            current["threads"] = int(m.group(1))
        elif m := SUBMITTED.match(line):
            external, slurm_id = m.groups()
            if external in jobs:
                jobs[external]["slurm"] = slurm_id
            else:  # a group job is submitted under its group id; its members were just listed
                last = next((j for j in reversed(jobs.values()) if j.get("group")), None)
                if last is not None:
                    last["group"]["slurm"] = slurm_id
                    groups[slurm_id] = last["group"]
        elif m := FINISHED.match(line):
            if m.group(1) in jobs:
                jobs[m.group(1)]["end"] = now
    return {"jobs": jobs, "groups": groups}


def work_seconds(workdir: Path, job: dict) -> float | None:
    bench = job.get("benchmark")
    if not bench or not (workdir / bench).is_file():
        return None
    lines = (workdir / bench).read_text().splitlines()
    return float(lines[1].split("\t")[0]) if len(lines) > 1 else None


def jobcomp(path: Path | None) -> dict[str, tuple[datetime, datetime, datetime]]:
    """SLURM job id -> (submit, start, end) from a jobcomp/filetxt record."""
    out = {}
    if path is None or not path.is_file():
        return out
    for line in path.read_text().splitlines():
        f = dict(re.findall(r"(\w+)=(\S*)", line))
        try:
            out[f["JobId"]] = tuple(datetime.fromisoformat(f[k]) for k in ("SubmitTime", "StartTime", "EndTime"))
        except (KeyError, ValueError):
            continue
    return out


def summarise(workdir: Path, log: Path, width: int = 2, record: Path | None = None) -> tuple[list[tuple], dict]:
    parsed = parse(log)
    jobs, groups = parsed["jobs"], parsed["groups"]
    rows = []
    for jid, job in jobs.items():
        if job.get("group") is not None or "end" not in job or job["start"] is None:
            continue
        s = work_seconds(workdir, job)
        wall = (job["end"] - job["start"]).total_seconds()
        kind = "local" if job["local"] or "slurm" not in job else "slurm"
        rows.append((kind, job["rule"], jid, job.get("slurm", ""), 1, wall, s, None if s is None else wall - s))
    for slurm_id, group in groups.items():
        members = [jobs[j] for j in group["members"] if "end" in jobs[j]]
        if not members:
            continue
        end = max(j["end"] for j in members)
        wall = (end - group["start"]).total_seconds()
        works = [work_seconds(workdir, j) for j in members]
        s = sum(w for w in works if w is not None) / min(width, len(members))
        rows.append(("group", group["name"], ",".join(group["members"]), slurm_id, len(members), wall, s, wall - s))
    times = jobcomp(record)
    split = []
    for i, r in enumerate(rows):
        if r[0] != "local" and r[3] in times and r[7] is not None:
            submit, start, end = times[r[3]]
            queue = (start - submit).total_seconds()
            in_job = (end - start).total_seconds() - r[6]
            rows[i] = r + (queue, in_job, r[7] - queue - in_job)
            split.append(r[7] - queue)
    cluster = split or [r[7] for r in rows if r[0] != "local" and r[7] is not None]
    starts = [j["start"] for j in jobs.values() if j["start"] is not None]
    ends = [j["end"] for j in jobs.values() if "end" in j]
    summary = {
        "jobs": len(jobs),
        "cluster_jobs": sum(1 for r in rows if r[0] != "local"),
        "grouped_jobs": sum(r[4] for r in rows if r[0] == "group"),
        "local_jobs": sum(1 for r in rows if r[0] == "local"),
        "overhead_excludes_queue": bool(split),
        "median_overhead_s": statistics.median(cluster) if cluster else None,
        "mean_overhead_s": statistics.mean(cluster) if cluster else None,
        "elapsed_s": (max(ends) - min(starts)).total_seconds() if starts and ends else None,
    }
    return rows, summary


def main(argv: list[str]) -> int:
    if not argv:
        print(__doc__, file=sys.stderr)
        return 2
    record = None
    if "--jobcomp" in argv:
        i = argv.index("--jobcomp")
        record = Path(argv[i + 1])
        argv = argv[:i] + argv[i + 2:]
    workdir = Path(argv[0])
    if len(argv) > 1:
        log = Path(argv[1])
    else:
        logs = sorted((workdir / ".snakemake" / "log").glob("*.snakemake.log"))
        if not logs:
            print(f"no Snakemake log in {workdir}/.snakemake/log", file=sys.stderr)
            return 1
        log = logs[-1]
    rows, summary = summarise(workdir, log, record=record)
    fmt = lambda v: "" if v is None else f"{v:.1f}"  # noqa: E731
    print("kind\trule\tjobs\tslurm_id\tn\twall_s\twork_s\toverhead_s\tqueue_s\tin_job_s\tdetect_s")
    for r in sorted(rows, key=lambda r: (r[0], r[1])):
        kind, rule, jid, slurm_id, n, wall, work, over = r[:8]
        split = "\t".join(fmt(v) for v in r[8:]) if len(r) > 8 else "\t\t"
        print(f"{kind}\t{rule}\t{jid}\t{slurm_id}\t{n}\t{wall:.0f}\t{fmt(work)}\t{fmt(over)}\t{split}")
    print()
    for key, value in summary.items():
        print(f"{key}\t{'' if value is None else round(value, 1)}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
