# Shared helpers of the stages' files (workflow/rules/<stage>.smk): the targets modules, the lists of
# outputs that the targets `all` and `figures` collect and the raw inputs whose checksums the
# document records, the readers of the checkpoints, the one geometry run and the OpenSim model
# input. File names and what each stage computes from the config live in its targets module
# (rtsa.<stage>.targets; the figures' in rtsa.figures.registry); threads, memory, wall time,
# priorities, groups and job layouts in rtsa.resources. A stage's file reads its own targets
# module, the config and these helpers, never the globals of another stage's file.
from pathlib import Path

from snakemake.exceptions import WorkflowError

from rtsa import resources as RES  # threads, memory, wall time, priorities, groups (docs/cluster.md)
from rtsa import source as data_source  # demo or configured study; the demo's paths
from rtsa.cohort import targets as cohort_targets
from rtsa.figures import registry as figure_registry
from rtsa.geometry import targets as geometry_targets
from rtsa.magnification import targets as magnification_targets
from rtsa.msk import targets as msk_targets
from rtsa.patients import targets as patients_targets
from rtsa.report import targets as report_targets
from rtsa.surgery import targets as surgery_targets
from rtsa.uncertainty import targets as uncertainty_targets
from rtsa.verification import drawn_ids
from rtsa.verification import targets as verification_targets


def checkout(rel):
    """A file of the checkout (config, schemas, captions, texts): as written in the checkout, absolute
    when the working directory is a study folder (`--directory`; rtsa.source.checkout_path)."""
    return data_source.checkout_path(workflow.basedir, rel)


# How every job that runs the geometry method runs it (stages 2 and 3, the uncertainty refits):
# built once, passed the same way by every such rule (`**GEOMETRY_RUN.params()`, its statistics input).
GEOMETRY_RUN = geometry_targets.geometry_run(config)

# The muscle models each msk_load job solves: the msk stage's (msk.models), and those whose
# anatomical load tables the virtual RTSA's comparisons read (surgery.model). The one place the
# two stages' lists meet: the msk stage knows nothing of the stages above it.
MSK_LOAD_MODELS = msk_targets.load_models(config, extra=surgery_targets.msk_models(config))
# The RTSA state's flexion trial whose change the msk stage's variants solve again (empty without
# the virtual RTSA): the same kind of meeting point.
MSK_VARIANT_PAIR = surgery_targets.msk_variant_pair(config)


def msk_model(wc=None):
    """The OpenSim model file, as the msk stage's input function: the model and trials are
    required (and their absence explained) only when a planned job reads them, so targets that
    need no OpenSim data run without them."""
    problems = msk_targets.data_problems(config)
    if problems:
        raise WorkflowError("msk stage: " + "\n".join(problems))
    return msk_targets.model_file(config)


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
    return [f for stem in _FIGURE_STEMS for f in figure_registry.files(config, stem)]


def stage_outputs():
    return list(_STAGE_OUTPUTS) + figure_outputs()


def figure_stems():
    return list(_FIGURE_STEMS)


def raw_inputs():
    return sorted(set(_RAW_INPUTS))


# --------------------------------------------------------------------------- checkpoint readers
# The shoulders of the checked geometry sheet (checkpoint geometry_sheet) and of the seeded draws
# (checkpoints verification_selection, sensitivity_selection), read when a rule's input needs them.
def _geometry_sheet():
    """The checked geometry sheet's rows (read once per version of the file)."""
    return geometry_targets.sheet_rows(checkpoints.geometry_sheet.get().output[0])


def geometry_included():
    return [sid for sid, row in _geometry_sheet().items() if row["excluded"] != "True"]


def _shoulder(wc):
    """The shoulder a job works on: its wildcard, or (no wildcard) the first included shoulder."""
    return getattr(wc, "shoulder", None) or geometry_included()[0]


def shoulder_inputs(wc):
    """A shoulder's files of the checked sheet (and the statistics its geometry run reads)."""
    row = _geometry_sheet()[_shoulder(wc)]
    stats = GEOMETRY_RUN.statistics_inputs
    return {c: row[c] for c in geometry_targets.FILE_COLUMNS} | ({"statistics": stats[0]} if stats else {})


def shoulder_row(wc):
    """A shoulder's row of the checked sheet, as the job's `row` parameter."""
    row = _geometry_sheet()[_shoulder(wc)]
    # ct_series (optional column: the series of a CT folder with several) only where the sheet
    # names one, so that the jobs' parameters of a sheet without it stay as they were
    series = (row.get("ct_series") or "").strip()
    return {c: row.get(c, "") for c in geometry_targets.ROW_COLUMNS} | ({"ct_series": series} if series else {})


def drawn(checkpoint):
    """The shoulders of a seeded draw (checkpoint verification_selection or sensitivity_selection)."""
    return drawn_ids(checkpoint.get().output[0])
