# Reproducible RTSA dissertation: `snakemake --cores 2` regenerates every stage on the demo
# cohort (or on real data configured in config/config.yaml). All logic lives in the `rtsa`
# package (src/rtsa); the rules are thin and their scripts only glue.
from pathlib import Path

from snakemake.exceptions import WorkflowError
from snakemake.utils import min_version

from rtsa.configcheck import ConfigError, cross_check, validate_node

min_version("9.0")


configfile: "config/config.yaml"


# The config is checked before any job runs, with one concise line per problem (key, value, what
# is allowed): rtsa.configcheck validates against the schemas, then cross-checks what a schema
# cannot express (cohort columns, ranges that must increase).
_SCHEMAS = Path(workflow.basedir) / "config" / "schema"
try:
    validate_node(config, _SCHEMAS / "config.schema.yaml")
    # Later stages own their schema files: config/schema/<section>.schema.yaml for a top-level
    # section, demo_<section>.schema.yaml for demo.<section>, data_<section>.schema.yaml for
    # data.<section>.
    for _section in ("plausibility", "geometry", "cohort", "verification", "sensitivity", "msk", "surgery", "report",
                     "uncertainty"):
        for _prefix, _parent, _where in (("", config, ""), ("demo_", config["demo"], "demo."),
                                         ("data_", config["data"], "data.")):
            _schema = _SCHEMAS / f"{_prefix}{_section}.schema.yaml"
            if _schema.exists():
                _parent.setdefault(_section, {})
                validate_node(_parent[_section], _schema, _where + _section)
    cross_check(config)
except ConfigError as _exc:
    raise WorkflowError(str(_exc)) from None


# One file per stage. Each reads its file names from its package's targets module
# (rtsa.<stage>.targets) and the helpers of common.smk; surgery.smk reuses msk.smk's rules
# (`use rule`), figures.smk makes the figure rules of every stage from rtsa.figures.registry, and
# report.smk collects what the others registered, so those three come after the ones they use.
include: "workflow/rules/common.smk"
include: "workflow/rules/demo.smk"
include: "workflow/rules/magnification.smk"
include: "workflow/rules/geometry.smk"
include: "workflow/rules/verification.smk"
include: "workflow/rules/cohort.smk"
include: "workflow/rules/msk.smk"
include: "workflow/rules/surgery.smk"
include: "workflow/rules/uncertainty.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/report.smk"


rule all:
    default_target: True
    input:
        stage_outputs(),
        rules.report.output,


rule figures:
    input:
        figure_outputs(),


# on demand (demo only): the COR and prolongation errors against the films' centring difference
# (docs/verification.md "Centring"); in `all` only with sensitivity.centring_in_document
rule centring:
    input:
        CENTRING_TARGET,


# on demand: each shoulder's measurement uncertainty (docs/uncertainty.md); in `all` only with
# uncertainty.in_document
rule uncertainty:
    input:
        UNC_TARGET,
