"""File names and targets of stage 3: virtual surgeries (Tab. 2) and sensitivity analyses
(Tab. 3-7), workflow/rules/verification.smk."""

from __future__ import annotations

from rtsa import source
from rtsa.geometry import targets as geometry
from rtsa.verification.sensitivity import ANALYSES

VERIFICATION = "results/verification"
SENSITIVITY = "results/sensitivity"
VER_SELECTION = f"{VERIFICATION}/selection.tsv"
VER_SHOULDER = VERIFICATION + "/shoulders/{shoulder}.json"
VIRTUAL_SURGERY = f"{VERIFICATION}/virtual_surgery.tsv"
SENS_SELECTION = f"{SENSITIVITY}/selection.tsv"
SENS_CELLS = SENSITIVITY + "/cells/{analysis}/{shoulder}.tsv"
SENS_LONG = SENSITIVITY + "/{analysis}.tsv"
SENS_TABLE = SENSITIVITY + "/{analysis}_table.tsv"
CACHE_CHECK = f"{SENSITIVITY}/cache_check.tsv"
# beyond the thesis, demo only (reads the ground truth): the films' centring difference (rtsa.verification.centring)
CENTRING_SHOULDER = SENSITIVITY + "/centring/{shoulder}.tsv"
CENTRING_LONG = f"{SENSITIVITY}/centring.tsv"
CENTRING_TABLE = f"{SENSITIVITY}/centring_table.tsv"


def virtual_cut(config) -> dict:
    """The virtual surgery's cut, config verification's keys of it (a parameter of every shoulder job)."""
    from rtsa.verification.virtual_surgery import cut_config

    return cut_config(config["verification"])


def analyses(config) -> list[str]:
    """The analyses of Tab. 3-7 this configuration runs, in the thesis's order."""
    chosen = set(config["sensitivity"]["analyses"])
    return [a for a in ANALYSES if a in chosen]


def centring_outputs(config) -> list[str]:
    """The tables of the on-demand target ``centring`` (none unless the geometry stage reads the demo)."""
    return [CENTRING_LONG, CENTRING_TABLE] if source.uses_demo(config, "geometry") else []


def centring_in_document(config) -> bool:
    """The centring analysis is in `all` and the document only with sensitivity.centring_in_document (on the demo)."""
    return bool(config["sensitivity"]["centring_in_document"]) and bool(centring_outputs(config))


def outputs(config) -> list[str]:
    return [VIRTUAL_SURGERY] + [p.format(analysis=a) for a in analyses(config) for p in (SENS_LONG, SENS_TABLE)]


# --------------------------------------------------------------------------- what the rules read
# The geometry stage's files that this stage's jobs read (workflow/rules/verification.smk reads
# its own stage's targets): the checked sheet (the draws' population and the shoulders' files) and
# a shoulder's default measurement (the sensitivity cells vary one setting from it).
GEOMETRY_SHEET = geometry.SHEET
GEOMETRY_SHOULDER = geometry.SHOULDER_JSON
#: the analyses of the on-demand cache check (sensitivity_cache_check): the first drawn shoulder's
#: cells re-run without the scan cache and the shared contour fits (rotation: the analysis whose
#: cells share the most fits)
CACHE_CHECK_ANALYSES = ["rotation", "ratio", "nodes"]


def cells_grids(config, analyses) -> dict[str, list]:
    """The grid of values of each of ``analyses`` (a sensitivity cells job's parameter)."""
    return {a: config["sensitivity"]["grids"][a] for a in analyses}


def on_demand_analyses(config) -> list[str]:
    """The analyses with a grid that ``all`` does not build (e.g. ``resection``): asked for by
    their table, one job per shoulder each."""
    chosen = analyses(config)
    return [a for a in ANALYSES if a not in chosen and a in config["sensitivity"]["grids"]]


def all_outputs(config) -> list[str]:
    """What `all` builds of this stage: :func:`outputs`, and the centring analysis's tables with
    sensitivity.centring_in_document (on the demo)."""
    return outputs(config) + (centring_outputs(config) if centring_in_document(config) else [])
