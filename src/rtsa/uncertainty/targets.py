"""File names and targets of the on-demand uncertainty stage (workflow/rules/uncertainty.smk)."""

from __future__ import annotations

from rtsa import source
from rtsa.geometry import targets as geometry
from rtsa.magnification import targets as magnification
from rtsa.verification import targets as verification

DIR = "results/uncertainty"
EDGE_NOISE = f"{DIR}/edge_noise.tsv"  # the magnification observers' scatter about their fitted edges
# one shoulder's draws and intervals, beside its geometry.json (the geometry stage never reads it:
# geometry.json does not depend on this on-demand target)
SHOULDER_JSON = "results/geometry/{shoulder}/uncertainty.json"
COHORT = f"{DIR}/cohort.tsv"  # results/geometry/cohort.tsv + the interval columns (rtsa.uncertainty.summary.interval_columns)
METHOD_ERROR = f"{DIR}/method_error.tsv"  # the method-error term per component (uncertainty.method_error)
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
    out = [EDGE_NOISE, METHOD_ERROR, COHORT, SUMMARY, STATISTICS]
    return out + ([COVERAGE] if source.uses_demo(config, "geometry") else [])


# --------------------------------------------------------------------------- what the rules read
# The files of the stages below that this stage's jobs read (workflow/rules/uncertainty.smk reads
# its own stage's targets), and what each job takes of the config.
SHOULDER_GEOMETRY = geometry.SHOULDER_JSON  # a shoulder's default measurement (the refits start from it)
GEOMETRY_COHORT = geometry.COHORT
#: the uncertainty settings the per-shoulder jobs do not use: in_document decides which targets
#: collect them, the others how the cohort job combines their draws
COHORT_KEYS = ("in_document", "method_error", "method_error_analyses", "coverage_factor")


def edge_noise_inputs(config) -> dict[str, str]:
    """The magnification study's readings and the observers' clicks (their scatter about the edges)."""
    return {"per_image": magnification.PER_IMAGE, "annotations": magnification.inputs(config)["annotations"]}


def edge_noise_params(config) -> dict:
    """The manual observers' clicks only (the automatic reading's are no clicks), and the fewest
    points of an edge (as the magnification study reads them)."""
    m = config["magnification"]
    return {"exclude_observers": [m["auto_observer"]], "min_points_per_edge": m["min_points_per_edge"]}


def shoulder_config(config) -> dict:
    """The uncertainty settings of a per-shoulder job (all but :data:`COHORT_KEYS`)."""
    return {k: v for k, v in config["uncertainty"].items() if k not in COHORT_KEYS}


def method_error_inputs(config) -> dict:
    """The tables the method-error term comes from (uncertainty.method_error): the virtual
    surgeries' (one table), or the sensitivity analyses' of uncertainty.method_error_analyses (a
    list), or none ([])."""
    u = config["uncertainty"]
    return {"virtual_surgery": verification.VIRTUAL_SURGERY if u["method_error"] == "virtual_surgery" else [],
            "sensitivity": [verification.SENS_LONG.format(analysis=a) for a in u["method_error_analyses"]]
            if u["method_error"] == "sensitivity" else []}


def all_outputs(config) -> list[str]:
    """What `all` builds of this on-demand stage: :func:`outputs` with uncertainty.in_document, else nothing."""
    return outputs(config) if in_document(config) else []
