"""The configuration is validated at start: a wrong key, type or path is refused by name, and so
is a missing key - config/config.yaml is the single source of every value (no schema defaults)."""

from __future__ import annotations

import copy

import pytest
import yaml
from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

from conftest import ROOT, project_config, run_snakemake
from rtsa.configcheck import schema_sections

SCHEMA = str(ROOT / "config" / "schema" / "config.schema.yaml")


def test_repository_config_is_valid(repo_config):
    validate(repo_config, SCHEMA)


def test_unknown_key_is_refused(repo_config):
    repo_config["magnification"]["true_diameter"] = 36.6  # misspelt key
    with pytest.raises(WorkflowError, match="true_diameter"):
        validate(repo_config, SCHEMA)


def test_wrong_type_is_refused(repo_config):
    repo_config["magnification"]["true_diameter_mm"] = "thirty-six"
    with pytest.raises(WorkflowError, match="thirty-six"):
        validate(repo_config, SCHEMA)


def test_bad_spacing_tag_is_refused(repo_config):
    repo_config["magnification"]["spacing_tag"] = "SpacingOfPixels"
    with pytest.raises(WorkflowError, match="SpacingOfPixels"):
        validate(repo_config, SCHEMA)


def test_workflow_refuses_bad_config_and_missing_data_path(workflow_copy, repo_config):
    bad = dict(repo_config, magnification=dict(repo_config["magnification"], alpha="0.05x"))
    proc = run_snakemake(workflow_copy(bad, "bad_type"), "-n", check=False)
    assert proc.returncode != 0 and "0.05x" in proc.stdout + proc.stderr

    missing = repo_config
    missing["data"]["magnification"]["sheet"] = "/nonexistent/radiographs.tsv"
    proc = run_snakemake(workflow_copy(missing, "bad_path"), "-n", check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert "data.magnification.sheet" in out and "/nonexistent/radiographs.tsv" in out


# ------------------------------------------------------------------------------------------
# config/config.yaml is the single source of every value: the schemas describe and require the
# keys but set no defaults, and config.yaml has every key that any schema declares.
SCHEMA_DIR = ROOT / "config" / "schema"


def _schema_nodes(config: dict):
    """(schema file, the config node it validates, dotted name) for every schema the workflow
    applies (rtsa.configcheck.schema_sections: config.schema.yaml the whole config, then
    <section>, demo_<section> and data_<section>.schema.yaml)."""
    for path, keys in schema_sections(SCHEMA_DIR):
        node = config
        for key in keys:
            node = node[key]
        yield path, node, ".".join(keys)


def _section_schemas(config: dict):
    """The section schemas of :func:`_schema_nodes` (all but config.schema.yaml)."""
    return [(path, node, dotted) for path, node, dotted in _schema_nodes(config) if dotted]


def _resolve(node: dict, root: dict) -> dict:
    while isinstance(node, dict) and "$ref" in node:
        target = root
        for part in node["$ref"].lstrip("#/").split("/"):
            target = target[part]
        node = {**target, **{k: v for k, v in node.items() if k != "$ref"}}
    return node


def _missing_keys(schema: dict, value, where: str, root: dict) -> list[str]:
    """Properties declared by ``schema`` (recursively, through $ref, maps and list items) that
    ``value`` from config.yaml lacks."""
    schema = _resolve(schema, root)
    out = []
    if isinstance(value, dict):
        for key, sub in (schema.get("properties") or {}).items():
            if key not in value:
                out.append(f"{where}.{key}".lstrip("."))
            else:
                out += _missing_keys(sub, value[key], f"{where}.{key}", root)
        if isinstance(schema.get("additionalProperties"), dict):
            for key, item in value.items():
                if key not in (schema.get("properties") or {}):
                    out += _missing_keys(schema["additionalProperties"], item, f"{where}.{key}", root)
    elif isinstance(value, list) and isinstance(schema.get("items"), dict):
        for i, item in enumerate(value):
            out += _missing_keys(schema["items"], item, f"{where}[{i}]", root)
    return out


def _defaults(node, where=""):
    if isinstance(node, dict):
        for key, sub in node.items():
            if key == "default":
                yield where or "<top>"
            yield from _defaults(sub, f"{where}.{key}")
    elif isinstance(node, list):
        for i, sub in enumerate(node):
            yield from _defaults(sub, f"{where}[{i}]")


def test_every_schema_file_names_a_part_of_config_yaml():
    # (that the workflow applies every one: tests/test_architecture.py)
    applied = {p.name: dotted for p, _, dotted in _schema_nodes(project_config())}  # a KeyError names none
    assert set(applied) == {p.name for p in SCHEMA_DIR.glob("*.schema.yaml")} and "geometry" in applied.values()


def test_no_schema_sets_a_default():
    found = {p.name: list(_defaults(yaml.safe_load(p.read_text()))) for p in SCHEMA_DIR.glob("*.schema.yaml")}
    assert {k: v for k, v in found.items() if v} == {}


def test_every_declared_property_is_in_config_yaml():
    config = project_config()
    missing = []
    for path, node, dotted in _schema_nodes(config):
        schema = yaml.safe_load(path.read_text())
        missing += [f"{path.name}: {k}" for k in _missing_keys(schema, node, dotted, schema)]
    assert missing == []


def test_every_schema_validates_its_part_of_config_yaml_and_adds_nothing():
    config = project_config()
    before = copy.deepcopy(config)
    validate(config, SCHEMA)
    for path, node, _ in _section_schemas(config):
        validate(node, str(path))
    assert config == before  # no schema filled anything in


@pytest.mark.parametrize("dotted", ["magnification.alpha", "data.msk.model_file", "demo.magnification.rows",
                                    "geometry.min_iou_humerus", "demo.geometry.ct_bone_hu", "cohort.anova.surgeon.order",
                                    "msk.solver.residual_tol_Nm", "surgery.safe_zone.contour_levels",
                                    "sensitivity.cache_scans", "report.pdf", "cohort"])
def test_a_config_lacking_a_key_is_refused_naming_it(dotted):
    config = project_config()
    *parents, key = dotted.split(".")
    node = config
    for part in parents:
        node = node[part]
    del node[key]
    with pytest.raises(WorkflowError, match=f"'{key}' is a required property"):
        validate(config, SCHEMA)
        for path, section, _ in _section_schemas(config):
            validate(section, str(path))


def test_workflow_refuses_a_config_lacking_a_key(workflow_copy):
    config = project_config()
    del config["geometry"]["min_iou_humerus"]
    proc = run_snakemake(workflow_copy(config, "missing_key"), "-n", check=False)
    assert proc.returncode != 0 and "'min_iou_humerus' is a required property" in proc.stdout + proc.stderr


def test_library_fallbacks_are_the_config_values():
    # the two constants the package keeps beside the config, for use without one, must not drift
    from rtsa.demo.implant import HUMERAL_BODY_DIAMETER_MM
    from rtsa.figures.style import DEFAULT_STYLE

    config = project_config()
    assert DEFAULT_STYLE == {k: v for k, v in config["figures"].items() if k in DEFAULT_STYLE}
    assert set(config["figures"]) - set(DEFAULT_STYLE) == set()
    assert HUMERAL_BODY_DIAMETER_MM == config["magnification"]["true_diameter_mm"]
