"""The table of measured against declared resources of docs/cluster.md.

    PYTHONPATH=src .venv/bin/python tools/slurm/resources_table.py BENCHMARKS_DIR > table.md

Reads every benchmark file below BENCHMARKS_DIR (the benchmarks/ folder of a run, columns s and
max_rss), assigns it to its rule by the rules' benchmark patterns (figure rules also by their
number: an older run wrote benchmarks/figures/fig71.tsv) and prints, per rule, the number of
jobs measured, the slowest job's seconds, the largest max_rss, and what the rule declares
(threads, mem_mb, runtime; "CT" where the value scales with the shoulder's CT series, given for
the demo's 1.4 MB series), where it runs (local: the submitting host; a group name) and the values
rtsa.resources derives from the measurement.
"""

from __future__ import annotations

import re
import shutil
import sys
import tempfile
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]
DEMO_CT_MB = 1.4


def load_rules():
    from snakemake.api import SnakemakeApi
    from snakemake.settings.types import OutputSettings, ResourceSettings

    tmp = Path(tempfile.mkdtemp(prefix="rtsa-rules-"))
    shutil.copy2(ROOT / "Snakefile", tmp / "Snakefile")
    for sub in ("config", "workflow"):
        shutil.copytree(ROOT / sub, tmp / sub)
    # the copy reads the same model data: relative data paths made absolute against the checkout
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    msk = cfg["data"]["msk"]
    if msk.get("model_dir") and not Path(msk["model_dir"]).is_absolute():
        msk["model_dir"] = str((ROOT / msk["model_dir"]).resolve())
    (tmp / "config" / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    try:
        with SnakemakeApi(OutputSettings()) as api:
            wf = api.workflow(resource_settings=ResourceSettings(cores=2), snakefile=tmp / "Snakefile",
                              workdir=tmp)._workflow
            return [r for r in wf.rules if not r.norun], set(wf._localrules)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def pattern(bench: str) -> re.Pattern:
    parts = re.split(r"(\{[^}]+\})", bench)
    return re.compile("".join("[^/]+" if p.startswith("{") else re.escape(p) for p in parts) + "$")


def main(argv: list[str]) -> int:
    if not argv:
        print(__doc__, file=sys.stderr)
        return 2
    sys.path.insert(0, str(ROOT / "src"))
    from rtsa import resources as RES

    bench_dir = Path(argv[0])
    rules, local = load_rules()
    exact = {str(r.benchmark): r for r in rules if r.benchmark and "{" not in str(r.benchmark)}
    patterned = [(pattern(str(r.benchmark)), r) for r in rules if r.benchmark and "{" in str(r.benchmark)]
    measured: dict[str, list[tuple[float, float]]] = {}
    for f in sorted(bench_dir.rglob("*.tsv")):
        rel = "benchmarks/" + str(f.relative_to(bench_dir))
        rule = exact.get(rel) or next((r for p, r in patterned if p.match(rel)), None)
        if rule is None and (m := re.match(r"benchmarks/figures/(fig\d+)\.tsv$", rel)):
            rule = next((r for r in rules if r.name.startswith(m.group(1) + "_")), None)
        if rule is None:
            continue
        lines = f.read_text().splitlines()
        head, row = lines[0].split("\t"), lines[1].split("\t")
        rec = dict(zip(head, row))
        measured.setdefault(rule.name, []).append((float(rec["s"]), float(rec["max_rss"])))

    def declared(rule, name):
        res = rule.resources[name]
        return "CT" if res.is_evaluable() else res.value

    print("| rule | jobs | s (max) | max_rss MB | runs | threads | mem_mb | runtime min | from measurement: mem_mb, runtime |")
    print("|---|---:|---:|---:|---|---:|---:|---:|---|")
    for rule in rules:
        runs = "local" if rule.name in local else (f"group {rule._group}" if rule._group else "job")
        threads = rule.resources["_cores"].value
        mem, runtime = declared(rule, "mem_mb"), declared(rule, "runtime")
        if mem == "CT":
            mem = f"CT ({RES.mem_mb(RES.GEOMETRY_BASE_RSS_MB + RES.GEOMETRY_RSS_PER_CT_MB * DEMO_CT_MB)})"
        if rule.name in measured:
            jobs = measured[rule.name]
            s = max(j[0] for j in jobs)
            rss = max(j[1] for j in jobs)
            derived = f"{RES.mem_mb(rss)}, {RES.runtime_min(s)}"
            print(f"| {rule.name} | {len(jobs)} | {s:.1f} | {rss:.0f} | {runs} | {threads} | {mem} | {runtime} | {derived} |")
        else:
            print(f"| {rule.name} | 0 | | | {runs} | {threads} | {mem} | {runtime} | not measured |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
