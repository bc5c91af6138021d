"""File names of the document stage (workflow/rules/report.smk)."""

from __future__ import annotations

from pathlib import Path

import yaml

from rtsa import source
from rtsa.io import INT, STR, Table

DIR = "results/report"
HTML = f"{DIR}/dissertation.html"
PDF = f"{DIR}/dissertation.pdf"
# SHA-256 and size of every raw input file: the reproducibility record beside the document,
# which shows them per folder (report.raw_inputs_depth)
RAW_INPUTS = Table(f"{DIR}/raw_inputs.tsv", "raw input file: its size, SHA-256 and the folder the document lists it "
                   "under", {"file": STR, "bytes": INT, "sha256": STR, "folder": STR})

# the data check (target `check`, rtsa.report.check): every input of every stage with its problems
CHECK = Table("results/check/inputs.tsv", "input of a stage (a radiograph, a shoulder, a reading, the stage itself) "
              "and one check of it: ok, excluded (why), problem (what would not be computable or stop the run) or "
              "info", {"stage": STR, "item": STR, "check": STR, "status": STR, "value": STR, "detail": STR})


def check_params(config) -> dict:
    """What the data check's job uses of the config, keys sorted (:func:`rtsa.report.check.check_params`)."""
    from rtsa.report.check import check_params as params

    return params(config)


def check_inputs(config) -> dict[str, list[str]]:
    """The raw inputs the data check reads, per data section (none of a stage that does not run)."""
    from rtsa.geometry import targets as geometry
    from rtsa.magnification import targets as magnification

    out = {"magnification": [], "geometry": []}
    if source.stage_runs(config, "magnification"):
        out["magnification"] = list(magnification.inputs(config).values())
    if source.stage_runs(config, "geometry"):
        out["geometry"] = [geometry.sheet_input(config)]
    return out


def check_sources(config) -> dict:
    """Where the data check finds each stage's inputs: ``magnification`` (sheet, images_root,
    annotations) and ``geometry`` (sheet, root), None for a stage that does not run."""
    from rtsa.geometry import targets as geometry
    from rtsa.magnification import targets as magnification

    out = {"magnification": None, "geometry": None}
    if source.stage_runs(config, "magnification"):
        m = magnification.inputs(config)
        out["magnification"] = {"sheet": m["sheet"], "images_root": magnification.images_root(config, m["sheet"],
                                                                                             m["images"]),
                                "annotations": m["annotations"]}
    if source.stage_runs(config, "geometry"):
        sheet = geometry.sheet_input(config)
        out["geometry"] = {"sheet": sheet, "root": geometry.sheet_root(config, sheet)}
    return out


def pdf_outputs(config) -> list[str]:
    """The PDF when report.pdf asks for it (WeasyPrint)."""
    return [PDF] if config["report"]["pdf"] else []


def outputs(config) -> list[str]:
    return [HTML, RAW_INPUTS] + pdf_outputs(config)


# --------------------------------------------------------------------------- what the rule reads
#: the chapters, their texts, tables and sentences (docs/report.md)
SPEC = "workflow/report/dissertation.yaml"
#: the page layout: the package's templates (a change to one rebuilds the document)
TEMPLATES = Path(__file__).with_name("templates")
TEMPLATE = str(TEMPLATES / "dissertation.html.j2")


def captions(checkout: str | Path = ".") -> list[str]:
    """Every caption file of the figures and tables (rtsa.figures.registry.CAPTIONS below the
    ``checkout``, as given: relative in the checkout, absolute from a study folder), sorted."""
    from rtsa.figures import registry

    return sorted(str(p) for p in (Path(checkout) / registry.CAPTIONS).glob("*.rst"))


def chapter_figures(config) -> dict[str, list[str]]:
    """Chapter id (= stage) -> the stems of its figures (rtsa.figures.registry)."""
    from rtsa.figures import registry

    return registry.by_stage(registry.figures(config))


#: the defaults every run's settings are compared with (the document's provenance)
DEFAULTS = "config/config.yaml"


def defaults(checkout) -> dict:
    """The checkout's config/config.yaml as the Snakefile reads it before any overlay (its paths of
    checkout files resolved as there): what the document compares the run's settings with."""
    with open(source.checkout_path(checkout, DEFAULTS), encoding="utf-8") as fh:
        cfg = yaml.safe_load(fh)
    source.resolve_checkout_defaults(cfg, checkout)
    return cfg
