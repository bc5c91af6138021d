"""File names and targets of the on-demand uncertainty stage (workflow/rules/uncertainty.smk)."""

from __future__ import annotations

from rtsa.demo import targets as demo

DIR = "results/uncertainty"
EDGE_NOISE = f"{DIR}/edge_noise.tsv"  # the magnification observers' scatter about their fitted edges
SHOULDER_JSON = DIR + "/{shoulder}/uncertainty.json"  # one shoulder's draws and intervals
COHORT = f"{DIR}/cohort.tsv"  # results/geometry/cohort.tsv + <component>_lo / _hi
SUMMARY = f"{DIR}/summary.tsv"  # per component: interval widths, noise, warm start, cost
STATISTICS = f"{DIR}/statistics.tsv"  # the cohort's t-tests across the draws
COVERAGE = f"{DIR}/coverage.tsv"  # demo only: how often the intervals hold the true value
# measured on the demo (benchmarks/uncertainty/<shoulder>.tsv, docs/uncertainty.md): CPU seconds
# of one warm-started refit, and of reading the shoulder's CT and radiographs once
DRAW_S = 0.9
LOAD_S = 3.0


def in_document(config) -> bool:
    """The uncertainty outputs are in `all` and the document only with uncertainty.in_document."""
    return bool(config["uncertainty"]["in_document"])


def shoulder_seconds(config) -> float:
    """Demo-size CPU seconds of one shoulder's job: its files, the warm-start check, the draws."""
    return LOAD_S + (int(config["uncertainty"]["draws"]) + 1) * DRAW_S


def outputs(config) -> list[str]:
    """The tables of the target `uncertainty` (the coverage on the demo only)."""
    out = [EDGE_NOISE, COHORT, SUMMARY, STATISTICS]
    return out + ([COVERAGE] if demo.uses_demo(config, "geometry") else [])
