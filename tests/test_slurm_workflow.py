"""End to end on a real SLURM: a small demo (a few radiographs and shoulders, one trial per motion,
one muscle model, two figures) through `snakemake --profile profiles/slurm` on the one-node test
cluster of tools/slurm/start.sh, against the same workflow run locally.

Checks that the jobs went through sbatch (their SLURM ids in Snakemake's output, in SLURM's job
record and as kept SLURM logs), that small jobs ran as group jobs and tables on the submitting
host, that no job was too big for the partition, and that every file under results/ is
byte-identical to the local run's (tables less their wall-clock columns: the solver's timing in
the joint-load tables, the automatic edge reading's time per image).
Skipped where no SLURM answers (`.ci/run` starts one when it can)."""

from __future__ import annotations

import csv
import io
import os
import re
import shutil
import signal
import subprocess
import time
from pathlib import Path

import pytest
import yaml

from conftest import ROOT, SNAKEMAKE, copy_workflow, figure_file, table

SLURM_DIR = Path(os.environ.get("RTSA_SLURM_DIR", "/var/tmp/rtsa-slurm"))
PARTITIONS = SLURM_DIR / "partitions.yaml"  # written by tools/slurm/start.sh
JOBCOMP = SLURM_DIR / "jobcomp.log"
TIMEOUT_S = 3600  # a guard against a hang only (a slow or busy machine takes longer)

TARGETS = ([table(name) for name in ("magnification.ICC", "magnification.STATISTICS", "magnification.VALIDATION",
                                     "geometry.COHORT", "geometry.VALIDATION", "geometry.FIGURE_INDEX", "msk.TAB08",
                                     "msk.SUMMARY")]
           + [figure_file("fig71_magnification_histogram"), figure_file("fig72_magnification_regression")])
# wall-clock columns (how long the solver took per frame, the edge reader per image, a sensitivity
# cell or the search check), different in any two runs
TIMING_COLUMNS = {"solve_ms", "solve_cpu_ms", "solve_ms_per_frame", "solve_cpu_ms_per_frame", "seconds", "cpu_s"}


def slurm_node_state() -> str | None:
    """The state of the default partition's node as sinfo reports it, None when no SLURM answers."""
    if shutil.which("sinfo") is None or shutil.which("sbatch") is None:
        return None
    try:
        proc = subprocess.run(["sinfo", "-h", "-N", "-o", "%t"], capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired):
        return None
    states = proc.stdout.split()
    return states[0] if proc.returncode == 0 and states else None


_STATE = slurm_node_state()
pytestmark = [
    pytest.mark.slurm,
    pytest.mark.workflow,
    pytest.mark.skipif(
        _STATE not in ("idle", "mix", "alloc"),
        reason=f"no SLURM node ready here (sinfo: {_STATE or 'no answer'}); "
        "tools/slurm/start.sh starts a one-node SLURM (as root, with apt)",
    ),
]


def slurm_config() -> dict:
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    cfg["demo"]["magnification"].update(n_images=14, n_independent_images=5, n_independent_observers=3)
    cfg["demo"]["geometry"]["only_shoulders"] = ["G02", "G04"]
    cfg["demo"]["geometry"]["anatomy"] = "analytic"  # fast
    cfg["geometry"].update(rotation_increment_deg=10.0, magnification_range_pct=[5.0, 20.0],
                           magnification_step_pct=1.0)
    m = cfg["msk"]
    # one trial per motion (the stage's figures and the surgery stage's settings name one of each)
    m["trials"] = {"abd01": "abduction", "flx01": "flexion", "shrug01": "shrug"}
    m["models"] = ["thelen"]
    m["reference_model"] = "thelen"
    m["max_frames"] = 4
    cfg["figures"].update(dpi=72, formats=["pdf", "png"])
    return cfg


def _cancel(run_id: str | None) -> None:
    """Cancel whatever this run left queued or running (a killed Snakemake does not)."""
    if run_id:
        subprocess.run(["scancel", "--name", run_id], capture_output=True, timeout=60)


def _tables_equal_but_timing(a: Path, b: Path) -> bool:
    rows_a = list(csv.reader(io.StringIO(a.read_text()), delimiter="\t"))
    rows_b = list(csv.reader(io.StringIO(b.read_text()), delimiter="\t"))
    if not rows_a or not rows_b or rows_a[0] != rows_b[0] or len(rows_a) != len(rows_b):
        return False
    keep = [i for i, name in enumerate(rows_a[0]) if name not in TIMING_COLUMNS]
    return all([r[i] for i in keep] == [s[i] for i in keep] for r, s in zip(rows_a, rows_b))


def _files(root: Path) -> dict[str, Path]:
    return {str(p.relative_to(root)): p for p in sorted((root / "results").rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("slurm")
    cfg = slurm_config()
    local = copy_workflow(base / "local", cfg)
    cluster = copy_workflow(base / "slurm", cfg)  # with profiles/

    t0 = time.monotonic()
    # the local reference runs beside the SLURM run (it waits for SLURM's status checks anyway)
    local_proc = subprocess.Popen([SNAKEMAKE, "--cores", "2", *TARGETS, "--quiet", "rules"], cwd=local,
                                  stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    cmd = [SNAKEMAKE, "--profile", "profiles/slurm", *TARGETS,
           # the test's jobs take seconds: look at them sooner than the profile's 10 s
           "--slurm-init-seconds-before-status-checks", "2"]
    if PARTITIONS.is_file():
        cmd += ["--slurm-partition-config", str(PARTITIONS)]
    out_file = cluster / "snakemake-slurm.out"
    with open(out_file, "w") as out:
        proc = subprocess.Popen(cmd, cwd=cluster, stdout=out, stderr=subprocess.STDOUT, text=True,
                                start_new_session=True)
        try:
            rc = proc.wait(timeout=TIMEOUT_S)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGTERM)
            proc.wait(timeout=60)
            rc = None
        finally:
            m = re.search(r"SLURM run ID: (\S+)", out_file.read_text())
            _cancel(m.group(1) if m else None)
    slurm_s = time.monotonic() - t0
    local_out, _ = local_proc.communicate(timeout=TIMEOUT_S)
    text = out_file.read_text()
    assert rc is not None, f"the SLURM run did not end within {TIMEOUT_S} s:\n{text[-4000:]}"
    assert rc == 0, f"snakemake --profile profiles/slurm failed ({rc}):\n{text[-6000:]}"
    assert local_proc.returncode == 0, f"the local run failed:\n{local_out[-4000:]}"
    print(f"SLURM run {slurm_s:.0f} s (local run beside it {time.monotonic() - t0:.0f} s in all)")
    return {"local": local, "slurm": cluster, "out": text}


def test_jobs_went_through_sbatch(runs):
    out, cluster = runs["out"], runs["slurm"]
    ids = re.findall(r"has been submitted with SLURM jobid (\d+)", out)
    assert len(ids) >= 4, out[-3000:]
    # SLURM itself knows them: its job record (jobcomp/filetxt of start.sh), else squeue's history
    if JOBCOMP.is_file():
        record = {m.group(1): m.group(2) for m in re.finditer(r"JobId=(\d+) .*?JobState=(\S+)", JOBCOMP.read_text())}
    else:
        proc = subprocess.run(["squeue", "--states=all", "-h", "-o", "%i %T", "-j", ",".join(ids)],
                              capture_output=True, text=True)
        record = dict(line.split() for line in proc.stdout.splitlines())
    assert {i: record.get(i) for i in ids} == {i: "COMPLETED" for i in ids}
    # one kept SLURM log per job (slurm-keep-successful-logs), without the job's environment
    # (the job step logs it as "environment: environ({...})" under --verbose)
    logs = {p.stem: p for p in (cluster / "logs/slurm").rglob("*.log")}
    assert set(ids) <= set(logs), sorted(logs)
    assert all("environment: environ(" not in logs[i].read_text() for i in ids)


def test_small_jobs_grouped_and_tables_local(runs):
    out, cluster = runs["out"], runs["slurm"]
    groups = {p.name for p in (cluster / "logs/slurm").iterdir() if p.name.startswith("group_")}
    assert any(g.startswith("group_shoulder_") for g in groups), groups
    assert any(g.startswith("group_msk_") for g in groups), groups
    assert any(g.startswith("group_figures_") for g in groups), groups
    for rule in ("localcheckpoint geometry_sheet:", "localrule geometry_cohort:", "localrule magnification_icc:",
                 "localrule msk_load_summary:"):
        assert rule in out
    # every job and group job fitted the partition (the plugin warns otherwise)
    assert "No suitable partition found" not in out
    # two shoulders, three trials: fewer SLURM jobs than rules run on the cluster (the groups, the
    # document and the shoulder gallery, which is a job of its own: docs/cluster.md)
    assert len(re.findall(r"has been submitted with SLURM jobid", out)) <= 7


def test_results_identical_to_local_run(runs):
    local, cluster = _files(runs["local"]), _files(runs["slurm"])
    assert set(local) == set(cluster)
    assert len(local) > 50
    differ = []
    for name, path in local.items():
        if path.read_bytes() == cluster[name].read_bytes():
            continue
        if name.endswith(".tsv") and _tables_equal_but_timing(path, cluster[name]):
            continue
        differ.append(name)
    assert differ == []
