# Shared helpers of the rule files: the lists of outputs that the target rules `all` and
# `figures` collect, and the raw inputs whose checksums the document records. File names live in
# each stage's targets module (rtsa.<stage>.targets); the figures in rtsa.figures.registry.
from pathlib import Path

from snakemake.exceptions import WorkflowError

from rtsa import resources as RES  # threads, memory and wall time of the jobs (docs/cluster.md)
from rtsa.cohort import targets as cohort_targets
from rtsa.demo import targets as demo_targets
from rtsa.figures import registry as figure_registry
from rtsa.geometry import targets as geometry_targets
from rtsa.magnification import targets as magnification_targets
from rtsa.msk import targets as msk_targets
from rtsa.surgery import targets as surgery_targets
from rtsa.verification import targets as verification_targets

FIGURES = "results/figures"


def msk_enabled():
    """The musculoskeletal stages run only with a model directory configured (data.msk.model_dir);
    an empty value skips them and the report states that no model was configured."""
    return figure_registry.msk_enabled(config)


def fig(stem):
    """Every configured file format of one figure."""
    return expand(f"{FIGURES}/{stem}.{{fmt}}", fmt=config["figures"]["formats"])


_STAGE_OUTPUTS = []
_FIGURE_STEMS = []
_RAW_INPUTS = []


def register(outputs=(), figures=(), raw=()):
    """Rule files call this to add their final outputs to `all` (and figures to `figures`),
    and the raw input files or folders they read to the report's provenance checksums."""
    _STAGE_OUTPUTS.extend(outputs)
    _FIGURE_STEMS.extend(figures)
    _RAW_INPUTS.extend(str(r) for r in raw)


def figure_outputs():
    return [f for stem in _FIGURE_STEMS for f in fig(stem)]


def stage_outputs():
    return list(_STAGE_OUTPUTS) + figure_outputs()


def figure_stems():
    return list(_FIGURE_STEMS)


def raw_inputs():
    return sorted(set(_RAW_INPUTS))
