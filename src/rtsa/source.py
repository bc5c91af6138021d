"""Where a stage's input comes from: the generated demo cohort or the configured study.

A stage reads the demo unless its real-data sheet is configured (``data.<stage>.sheet``). The demo's
files are written by workflow/rules/demo.smk (the generator, :mod:`rtsa.demo`) to the paths below;
its ground truth is kept apart, and only validation rules and tests read it.

This module is the bottom of the package's layers: every stage's targets module and rule file takes
the switch and the demo's paths from here, and it imports no stage and not the demo (which sits on
top and may import any stage).
"""

from __future__ import annotations

from pathlib import Path

DEMO = "results/demo"
DEMO_MAGNIFICATION = f"{DEMO}/magnification"
DEMO_MAGNIFICATION_SHEET = f"{DEMO_MAGNIFICATION}/radiographs.tsv"
DEMO_MAGNIFICATION_DICOM = f"{DEMO_MAGNIFICATION}/dicom"
DEMO_MAGNIFICATION_ANNOTATIONS = f"{DEMO_MAGNIFICATION}/annotations"
DEMO_MAGNIFICATION_TRUTH = f"{DEMO_MAGNIFICATION}/ground_truth.tsv"
DEMO_GEOMETRY = f"{DEMO}/geometry"
DEMO_GEOMETRY_SHEET = f"{DEMO_GEOMETRY}/shoulders.tsv"
DEMO_GEOMETRY_SHOULDERS = f"{DEMO_GEOMETRY}/shoulders"
DEMO_GEOMETRY_TRUTH = f"{DEMO_GEOMETRY}/ground_truth.tsv"


def data_path(config, section: str, key: str) -> str:
    """``config[data][section][key]`` ("" selects the demo)."""
    return config["data"][section][key] or ""


def uses_demo(config, section: str) -> bool:
    """The stage reads the generated demo when its real-data sheet is not configured."""
    return data_path(config, section, "sheet") == ""


# --------------------------------------------------------------------------- a study folder
#: the config overlay of a study folder (docs/own-study.md): the Snakefile merges it over
#: config/config.yaml when the working directory (``--directory``) holds one
STUDY_FILE = "study.yaml"
#: stage (= the document's chapter) -> the data sections it reads (directly or through the stages below;
#: the uncertainty's click noise is the magnification observers')
STAGE_DATA = {"magnification": ("magnification",), "geometry": ("geometry",), "verification": ("geometry",),
              "cohort": ("geometry",), "uncertainty": ("geometry", "magnification"), "centring": ("geometry",),
              "patients": ("geometry",)}


def in_study(config) -> bool:
    """The run is a study's (config study.active, set when the working directory holds study.yaml):
    a stage without configured data is absent instead of running on the demo."""
    return bool(config["study"]["active"])


def demo_asked(config, section: str) -> bool:
    """``data.<section>.demo``: the study runs this stage on the generated demo (no data of its own)."""
    return bool(config["data"][section].get("demo", False))


def section_runs(config, section: str) -> bool:
    """The stage of a data section runs: on its configured data, or on the demo (outside a study
    always, inside one only with ``data.<section>.demo: true``)."""
    return not uses_demo(config, section) or not in_study(config) or demo_asked(config, section)


def stage_runs(config, stage: str) -> bool:
    """A stage (chapter id) runs with this configuration as far as its data go (:data:`STAGE_DATA`;
    stages not listed depend on no demo data: True)."""
    return all(section_runs(config, section) for section in STAGE_DATA.get(stage, ()))


def absent_stages(config) -> dict[str, str]:
    """Chapter id -> why it is not in this study (empty outside a study): its data section has
    no sheet configured and no ``demo: true``."""
    out = {}
    for stage, sections in STAGE_DATA.items():
        section = next((s for s in sections if not section_runs(config, s)), None)
        if section is not None:
            own = f"no data configured (data.{section}.sheet is empty)"
            out[stage] = own if stage == section else f"it needs the {section} stage, which has {own}"
    return out


def checkout_path(checkout, rel: str) -> str:
    """A file of the checkout (the workflow's own: config, schemas, captions, the vendored OpenSim
    data) for the rules: ``rel`` unchanged when the working directory is the checkout (the demo's
    paths as ever), else the absolute path (a study folder run with ``--directory``)."""
    checkout = Path(checkout).resolve()
    if Path.cwd().resolve() == checkout or Path(rel).is_absolute():
        return str(rel)
    return str(checkout / rel)


#: the defaults of config/config.yaml that name files of the checkout (made absolute in a study folder)
CHECKOUT_KEYS = (("data", "msk", "model_dir"), ("msk", "muscle_table"), ("msk", "segment_table"))


def resolve_checkout_defaults(config, checkout) -> None:
    """Make the defaults' relative paths of checkout files (:data:`CHECKOUT_KEYS`) absolute, before a
    study's overlay is merged (whose own relative paths stay relative to the study folder)."""
    for keys in CHECKOUT_KEYS:
        node = config
        for k in keys[:-1]:
            node = node[k]
        if node[keys[-1]]:
            node[keys[-1]] = checkout_path(checkout, node[keys[-1]])


def demo_notices(config) -> dict[str, str]:
    """Chapter id -> a notice that the stage ran on the generated demo although the run has data of
    its own (a study's ``data.<section>.demo: true``, or a config naming some sheets but not
    this one): the document must not pass the demo's numbers off as the study's. Empty for the
    demo alone (no sheet configured) and for a run on data only."""
    configured = [s for s in ("magnification", "geometry") if not uses_demo(config, s)]
    if not configured and not in_study(config):
        return {}
    out = {}
    for stage, sections in STAGE_DATA.items():
        demo = [s for s in sections if uses_demo(config, s) and section_runs(config, s)]
        if demo:
            why = "data.{0}.demo: true".format(demo[0]) if in_study(config) else f"data.{demo[0]}.sheet is empty"
            out[stage] = (f"On the generated demo cohort, not the study's data ({why}): the numbers of this "
                          f"chapter are the synthetic demo's.")
    return out


# --------------------------------------------------------------------------- a job's params
def canonical(value):
    """``value`` with every mapping's keys in sorted order (lists kept in their order): the form of a
    config node a rule passes as a job's params, so that the order in which a config or a study's
    overlay writes its keys does not re-run the job (Snakemake compares params as written)."""
    if isinstance(value, dict):
        return {k: canonical(value[k]) for k in sorted(value)}
    return [canonical(v) for v in value] if isinstance(value, list) else value


def without(node: dict, *keys: str) -> dict:
    """A config section without the keys a job does not use, in :func:`canonical` form."""
    return canonical({k: v for k, v in node.items() if k not in keys})
