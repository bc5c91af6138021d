# Reproducible RTSA dissertation: `snakemake --cores 2` regenerates every stage on the demo
# cohort (or on real data configured in config/config.yaml). All logic lives in the `rtsa`
# package (src/rtsa); the rules only declare, and their scripts only glue.
from pathlib import Path

from snakemake.exceptions import WorkflowError
from snakemake.utils import min_version

from rtsa import source as data_source
from rtsa.configcheck import ConfigError, check_config

min_version("9.0")


# The defaults: config/config.yaml of the checkout (the folder of this file), also when the run's
# working directory is a study folder (`snakemake --directory <study>`, docs/own-study.md).
configfile: data_source.checkout_path(workflow.basedir, "config/config.yaml")


# The defaults' files of the checkout (the OpenSim model, Tab. 9 and 10) stay the checkout's when
# the working directory is another folder (unchanged in the checkout).
data_source.resolve_checkout_defaults(config, workflow.basedir)


# A study folder: its study.yaml is merged over the defaults (its relative paths are the study
# folder's), and a stage whose data it does not configure is absent, not run on the demo
# (rtsa.source.in_study).
if Path(data_source.STUDY_FILE).is_file():

    configfile: data_source.STUDY_FILE

    config["study"]["active"] = True


# The config is checked before any rule is read, with one concise line per problem (key, value,
# what is allowed): rtsa.configcheck validates it against every schema of config/schema/, then
# cross-checks what a schema cannot express and asks every stage for its own problems.
try:
    check_config(config, Path(workflow.basedir) / "config" / "schema")
except ConfigError as _exc:
    raise WorkflowError(str(_exc)) from None


# One file per stage, in data-flow order. Each reads its file names from its package's targets
# module (rtsa.<stage>.targets), the config and the helpers of common.smk; figures.smk makes the
# figure rules of every stage from rtsa.figures.registry, and report.smk collects what the others
# registered, so those two come last.
include: "workflow/rules/common.smk"
include: "workflow/rules/demo.smk"
include: "workflow/rules/magnification.smk"
include: "workflow/rules/geometry.smk"
include: "workflow/rules/verification.smk"
include: "workflow/rules/cohort.smk"
include: "workflow/rules/msk.smk"
include: "workflow/rules/surgery.smk"
include: "workflow/rules/uncertainty.smk"
include: "workflow/rules/patients.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/report.smk"


# The target rules collect what the stages' targets modules name (imported by common.smk).
rule all:
    default_target: True
    input:
        stage_outputs(),
        rules.report.output,


rule figures:
    input:
        figure_outputs(),


# on demand (demo only): the COR and prolongation errors against the films' centring difference
# (docs/verification.md "Centring"), its tables and Fig. 111; in `all` only with
# sensitivity.centring_in_document
rule centring:
    input:
        figure_registry.on_demand_target(
            config,
            "centring",
            (verification_targets.centring_outputs(config) if data_source.stage_runs(config, "centring") else []),
        ),


# on demand: each shoulder's measurement uncertainty (docs/uncertainty.md), its tables and Fig. 110;
# in `all` only with uncertainty.in_document
rule uncertainty:
    input:
        figure_registry.on_demand_target(
            config,
            "uncertainty",
            (uncertainty_targets.outputs(config) if data_source.stage_runs(config, "uncertainty") else []),
        ),


# on demand: each measured shoulder's own virtual RTSA (docs/patients.md), its tables, figures and
# cards; in `all` only with patients.in_document
rule patients:
    input:
        figure_registry.on_demand_target(
            config,
            "patients",
            (patients_targets.outputs(config) if patients_targets.enabled(config) else []),
        ),


# the data checked, no analysis: the config check (at start), then every input of every stage this
# configuration runs with its problems, one table (results/check/inputs.tsv) and a summary printed
# (docs/own-study.md: a study's first command)
rule check:
    input:
        rules.check_inputs.output,
