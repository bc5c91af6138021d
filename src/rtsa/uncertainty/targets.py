"""File names and targets of the on-demand uncertainty stage (workflow/rules/uncertainty.smk)."""

from __future__ import annotations

from rtsa import source
from rtsa.cohort import targets as cohort
from rtsa.geometry import targets as geometry
from rtsa.magnification import targets as magnification
from rtsa.verification import targets as verification
from rtsa.io import BOOL, FLOAT, INT, NUMBER, STR, Table

DIR = "results/uncertainty"
# the interval columns the cohort table adds per component, in order (rtsa.uncertainty.summary.interval_columns)
INTERVAL_SUFFIXES = ("lo", "hi", "sd", "annotation_lo", "annotation_hi", "method_sd", "nu_eff", "k")
# the magnification observers' scatter about their fitted edges
EDGE_NOISE = Table(f"{DIR}/edge_noise.tsv", "radiograph of the magnification study: its observers' scatter about "
                   "their fitted implant edges", {
    "image_id": STR, "n_readings": INT, "points_per_edge": INT, "diameter_mean_mm": FLOAT, "diameter_ss_mm2": FLOAT,
    "diameter_dof": INT, "gain_ss": FLOAT, "within_ss_mm2": FLOAT, "within_dof": INT})
# one shoulder's draws and intervals, beside its geometry.json (the geometry stage never reads it:
# geometry.json does not depend on this on-demand target)
SHOULDER_JSON = "results/geometry/{shoulder}/uncertainty.json"
# results/geometry/cohort.tsv + the interval columns (rtsa.uncertainty.summary.interval_columns)
COHORT = Table(f"{DIR}/cohort.tsv", "shoulder of the cohort with each component's interval", {
    **geometry.COHORT.dtypes, "{component}_{interval:" + "|".join(INTERVAL_SUFFIXES) + "}": FLOAT,
    "draws_usable": INT})
# the method-error term per component (uncertainty.method_error)
METHOD_ERROR = Table(f"{DIR}/method_error.tsv", "component: the method-error SD the intervals add, its source and "
                     "degrees of freedom", {"component": STR, "source": STR, "n": INT, "mean_mm": FLOAT,
                                            "rms_mm": FLOAT, "dof": NUMBER})
# per component: interval widths, noise, warm start, cost
SUMMARY = Table(f"{DIR}/summary.tsv", "component: the intervals' widths over the cohort, the noise, the warm start, "
                "the cost", {
    "component": STR, "n_shoulders": INT, "draws_usable_median": NUMBER, "contour_noise_mm": NUMBER,
    "edge_noise_mm": NUMBER, "median_width_mm": FLOAT, "max_width_mm": FLOAT, "mean_sd_mm": FLOAT,
    "warm_start_max_diff_mm": FLOAT, "cpu_s_per_draw_median": FLOAT})
# the cohort's t-tests across the draws
STATISTICS = Table(f"{DIR}/statistics.tsv", "t-test of the outcome (config cohort.ttests) across the draws", {
    "name": STR, "groups": STR, "variable": STR, "alpha": FLOAT, "p_default": FLOAT, "significant_default": BOOL,
    "n_draws": INT, "fraction_significant": NUMBER, "median_p": FLOAT, "p_lo": FLOAT, "p_hi": FLOAT,
    "difference_lo": FLOAT, "difference_hi": FLOAT})
# demo only: how often the intervals hold the true value
COVERAGE = Table(f"{DIR}/coverage.tsv", "demo only: component and kind of interval, how often it holds the true value",
                 {"component": STR, "interval": STR, "nominal": FLOAT, "n_shoulders": INT, "covered": INT,
                  "coverage": NUMBER, "ci_low": NUMBER, "ci_high": NUMBER, "nominal_in_ci": BOOL,
                  "mean_width_mm": FLOAT, "mean_abs_error_mm": FLOAT, "rms_error_mm": FLOAT, "mean_sd_mm": FLOAT,
                  "method_sd_mm": NUMBER, "nu_eff": FLOAT, "k": FLOAT})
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


def cohort_params(config) -> dict:
    """The cohort t-tests' settings the draws' statistics use: the cohort statistics' own
    (:func:`rtsa.cohort.targets.statistics_params`, keys sorted)."""
    return cohort.statistics_params(config)
