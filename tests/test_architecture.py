"""Rules of the house that a refactoring could break silently."""

from __future__ import annotations

import ast
import contextlib
import copy
import functools
import io
import json
import re
from dataclasses import dataclass
from pathlib import Path

import pytest
import snakemake.utils

import rtsa.configcheck
from conftest import ROOT, copy_workflow, load_config

SRC = ROOT / "src" / "rtsa"
TESTS = ROOT / "tests"
SCHEMA_DIR = ROOT / "config" / "schema"
# Target rules that only collect the outputs of other rules: no job runs for them, so they have
# no log and no benchmark. Any other rule without shell/script/run must be listed here.
COLLECTORS = {"all", "figures", "uncertainty", "patients", "centring", "check"}
# The one lint the project accepts: a pinned pip environment replaces per-rule conda
# environments (README "Conventions").
CONDA_LINT = "Specify a conda environment or container for each rule."


def _imports(path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            yield node.module


def test_library_never_imports_snakemake():
    offenders = [p.relative_to(ROOT).as_posix() for p in SRC.rglob("*.py")
                 if any(m.split(".")[0] == "snakemake" for m in _imports(p))]
    assert offenders == []


def test_only_validation_code_mentions_ground_truth():
    # analysis modules may not open the demo's ground truth; the demo generator writes it,
    # rtsa.source names where (for the rules, which hand it to validation rules only) and
    # validation functions compare with it.
    allowed_dirs = {"demo"}
    allowed_files = {SRC / "source.py"}
    offenders = []
    for p in SRC.rglob("*.py"):
        if p.parent.name in allowed_dirs or p in allowed_files:
            continue
        if "ground_truth.tsv" in p.read_text():
            offenders.append(p.relative_to(ROOT).as_posix())
    assert offenders == []


# ---------------------------------------------------------------------- layers: the demo on top

DEMO = SRC / "demo"
WORKFLOW = ROOT / "workflow"
# the workflow files that may use the demo: its rules and scripts, and the centring analysis's
# rule and script, which regenerate demo shoulders (the script hands the generator to
# rtsa.verification.centring)
DEMO_SCRIPTS = {"demo_geometry.py", "demo_magnification.py", "centring_shoulder.py"}
DEMO_RULE_FILES = {"demo.smk", "verification.smk"}


def _module_name(path: Path) -> str:
    rel = path.relative_to(SRC.parent).with_suffix("")
    return ".".join(rel.parts[:-1] if rel.name == "__init__" else rel.parts)


def _imported_modules(path: Path) -> set[str]:
    """Every module ``path`` imports, at the top or inside a function; ``from pkg import name``
    counts as ``pkg.name`` when that is a module of the package, else as ``pkg``."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            assert node.level == 0, f"{path}: relative import"
            for a in node.names:
                sub = SRC.parent.joinpath(*node.module.split("."), a.name)
                out.add(f"{node.module}.{a.name}" if sub.with_suffix(".py").is_file() or sub.is_dir() else node.module)
    return out


def _is_demo(module: str) -> bool:
    return module == "rtsa.demo" or module.startswith("rtsa.demo.")


def test_no_module_below_the_demo_imports_it():
    # the demo generator sits on top (it may import any stage); stages take the demo-or-study
    # switch and the demo's paths from rtsa.source, at the bottom
    offenders = {p.relative_to(ROOT).as_posix(): sorted(m for m in _imported_modules(p) if _is_demo(m))
                 for p in SRC.rglob("*.py") if DEMO not in p.parents}
    assert {k: v for k, v in offenders.items() if v} == {}
    scripts = {p.name for p in (WORKFLOW / "scripts").glob("*.py") if any(map(_is_demo, _imported_modules(p)))}
    assert scripts <= DEMO_SCRIPTS, sorted(scripts - DEMO_SCRIPTS)
    rule_files = {p.name for p in (WORKFLOW / "rules").glob("*.smk")
                  if "from rtsa.demo" in p.read_text() or "import rtsa.demo" in p.read_text()}
    assert rule_files <= DEMO_RULE_FILES, sorted(rule_files - DEMO_RULE_FILES)


def test_the_data_source_imports_no_stage():
    assert {m for m in _imported_modules(SRC / "source.py") if m.split(".")[0] == "rtsa"} == set()


def _demo_graph() -> dict[str, set[str]]:
    return {_module_name(p): {m for m in _imported_modules(p) if _is_demo(m) and m != "rtsa.demo"}
            for p in sorted(DEMO.glob("*.py"))}


def test_demo_modules_form_no_import_circle():
    graph = _demo_graph()
    assert len(graph) > 5 and any(graph.values())  # the walk sees the demo's modules and their imports
    circles, done = [], set()

    def visit(module, path):
        if module in path:
            circles.append(path[path.index(module):] + [module])
            return
        if module in done:
            return
        for dep in sorted(graph.get(module, ())):
            visit(dep, path + [module])
        done.add(module)

    for module in graph:
        visit(module, [])
    assert circles == []


def _private_uses_across_demo_modules(path: Path) -> list[str]:
    """``_name``s of another demo module that ``path`` imports, or reaches as an attribute of a
    demo module it imported (``from rtsa.demo import films`` ... ``films._x``)."""
    tree = ast.parse(path.read_text())
    modules, found = set(), []  # the names under which demo modules are bound in ``path``
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and _is_demo(node.module or ""):
            for a in node.names:
                if a.name.startswith("_"):
                    found.append(f"{node.module}.{a.name}")
                elif (DEMO / f"{a.name}.py").is_file() and node.module == "rtsa.demo":
                    modules.add(a.asname or a.name)
        elif isinstance(node, ast.Import):
            modules.update(a.asname for a in node.names if _is_demo(a.name) and a.asname)
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and node.attr.startswith("_") and not node.attr.startswith("__"):
            owner = ast.unparse(node.value)
            if owner in modules or _is_demo(owner):
                found.append(f"{owner}.{node.attr}")
    return found


def test_no_private_name_crosses_the_demo_modules():
    # a helper one demo module needs from another is public in the module that owns it
    offenders = {p.name: _private_uses_across_demo_modules(p) for p in sorted(DEMO.glob("*.py"))}
    assert {k: v for k, v in offenders.items() if v} == {}


def test_the_private_name_check_catches_one(tmp_path):
    probe = tmp_path / "probe.py"
    probe.write_text("from rtsa.demo import films\nfrom rtsa.demo.pose import _align\n"
                     "def f():\n    return films._outline_soft_tissue(2, 2), films.render_outlines\n")
    assert _private_uses_across_demo_modules(probe) == ["rtsa.demo.pose._align", "films._outline_soft_tissue"]


def test_demo_modules_have_one_job_each():
    # cohort draw, anatomies, implant, films, clicks, writers, orchestration: none grows past 800 lines
    sizes = {p.name: len(p.read_text().splitlines()) for p in DEMO.glob("*.py")}
    assert {k: n for k, n in sizes.items() if n > 800} == {}


def test_no_test_module_imports_another():
    # shared helpers live in conftest.py (``from conftest import ...``); a test module imported
    # by another couples the two, and a test or fixture imported with a helper is collected twice
    modules = {p.stem for p in TESTS.glob("test_*.py")}
    offenders = {p.name: sorted(m for m in set(_imports(p)) if m.split(".")[0] in modules)
                 for p in sorted(TESTS.glob("*.py"))}
    assert {name: mods for name, mods in offenders.items() if mods} == {}


# ------------------------------------------------------------------- the workflow as Snakemake reads it


@dataclass(frozen=True)
class RuleFacts:
    name: str
    checkpoint: bool
    log: bool
    benchmark: bool
    runs_job: bool  # has shell:, script:, run:, ... (not only input:)
    defined_at: tuple[str, int]  # (Snakefile, line of the compiled rule): the same for looped rules


@dataclass(frozen=True)
class ParsedWorkflow:
    rules: list[RuleFacts]
    lints: dict  # as `snakemake --lint json` prints it: {"snakefiles": [...], "rules": [...]}
    schemas: set[str]  # the schema files the Snakefile validated the config with (relative paths)


def parse_workflow(workdir: Path) -> ParsedWorkflow:
    """The workflow in ``workdir`` read by Snakemake's Python API (no DAG, no job): every rule,
    checkpoints and rules made in loops included, its lints, and the schema files passed to
    snakemake.utils.validate or rtsa.configcheck.validate_node while the Snakefile was read."""
    import rtsa.configcheck
    from snakemake.api import SnakemakeApi
    from snakemake.settings.types import OutputSettings, ResourceSettings

    schemas = set()
    real_validate = snakemake.utils.validate

    def recording_validate(data, schema, *args, **kwargs):
        # a relative schema path is relative to the Snakefile (in workdir); called from here, the
        # real validate cannot find the Snakefile from its caller, so it gets the absolute path
        path = workdir / schema
        schemas.add(path.resolve().relative_to(workdir.resolve()).as_posix())
        return real_validate(data, str(path), *args, **kwargs)

    real_validate_node = rtsa.configcheck.validate_node

    def recording_validate_node(data, schema, *args, **kwargs):
        path = workdir / schema
        schemas.add(path.resolve().relative_to(workdir.resolve()).as_posix())
        return real_validate_node(data, path, *args, **kwargs)

    lint_json = io.StringIO()
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(snakemake.utils, "validate", recording_validate)
        mp.setattr(rtsa.configcheck, "validate_node", recording_validate_node)
        with SnakemakeApi(OutputSettings(enable_file_logging=False)) as api:
            wf_api = api.workflow(ResourceSettings(cores=1), snakefile=workdir / "Snakefile", workdir=workdir)
            # the API has no public accessor of the parsed Workflow; list_rules() uses the same one
            rules = [RuleFacts(r.name, r.is_checkpoint, bool(r.log), bool(r.benchmark), not r.norun,
                               (r.snakefile, r.lineno))
                     for r in wf_api._workflow.rules]
            # (`snakemake --lint json` of 9.27 prints text; and its JSON writer fails on the
            # LocalSourceFile that rules made by `use rule` carry, so such values print as text)
            mp.setattr(json, "dumps", functools.partial(json.dumps, default=str))
            with contextlib.redirect_stdout(lint_json):
                wf_api.lint(json=True)
    return ParsedWorkflow(rules, json.loads(lint_json.getvalue()), schemas)


def rules_without_log_or_benchmark(parsed: ParsedWorkflow) -> dict[str, list[str]]:
    missing = {r.name: [what for what, has in (("log", r.log), ("benchmark", r.benchmark)) if not has]
               for r in parsed.rules if r.name not in COLLECTORS}
    return {name: what for name, what in missing.items() if what}


def unexpected_lints(parsed: ParsedWorkflow) -> list[tuple[str, str]]:
    """(where, lint title) of every lint but the accepted conda one."""
    found = [(item["for"].get("rule", item["for"]["snakefile"]), lint["title"])
             for group in ("snakefiles", "rules") for item in parsed.lints[group] for lint in item["lints"]]
    return [f for f in found if f[1] != CONDA_LINT]


@pytest.fixture(scope="module")
def parsed(tmp_path_factory) -> ParsedWorkflow:
    # a copy, so that Snakemake's .snakemake/ folder is not written into the checkout
    return parse_workflow(copy_workflow(tmp_path_factory.mktemp("parsed") / "wf"))


# rules added to a copy of the workflow: a looped rule without log and benchmark, a checkpoint
# without benchmark and an unlisted rule that only collects
BROKEN_RULES = '''

for _name in ("unlogged_a", "unlogged_b"):

    rule:
        name:
            _name
        output:
            f"results/{_name}.txt"
        shell:
            "touch {output}"


checkpoint unbenchmarked:
    output:
        "results/unbenchmarked.txt"
    log:
        "logs/unbenchmarked.log"
    shell:
        "touch {output} 2> {log}"


rule collect_more:
    input:
        "results/unbenchmarked.txt",
'''


@pytest.fixture(scope="module")
def parsed_broken(tmp_path_factory) -> ParsedWorkflow:
    wd = copy_workflow(tmp_path_factory.mktemp("parsed_broken") / "wf")
    with (wd / "workflow" / "rules" / "report.smk").open("a") as f:
        f.write(BROKEN_RULES)
    return parse_workflow(wd)


def test_the_parse_sees_checkpoints_looped_rules_and_collectors(parsed):
    names = [r.name for r in parsed.rules]
    assert len(names) == len(set(names)) and COLLECTORS <= set(names)
    assert any(r.checkpoint for r in parsed.rules)
    definitions = [r.defined_at for r in parsed.rules]
    assert any(definitions.count(d) > 1 for d in definitions)  # one rule statement, several rules


def test_rules_declare_log_and_benchmark(parsed):
    assert rules_without_log_or_benchmark(parsed) == {}


def test_only_the_listed_collectors_run_no_job(parsed):
    assert {r.name for r in parsed.rules if not r.runs_job} == COLLECTORS


def test_lint_reports_only_the_conda_environment(parsed):
    assert parsed.lints["rules"]  # the linter ran (and found the accepted lint)
    assert unexpected_lints(parsed) == []


def test_the_structure_checks_catch_a_rule_without_log(parsed_broken):
    assert rules_without_log_or_benchmark(parsed_broken) == {
        "unlogged_a": ["log", "benchmark"], "unlogged_b": ["log", "benchmark"], "unbenchmarked": ["benchmark"],
        "collect_more": ["log", "benchmark"]}
    assert {r.name for r in parsed_broken.rules if not r.runs_job} == COLLECTORS | {"collect_more"}
    assert ("unlogged_b", "No log directive defined") in unexpected_lints(parsed_broken)


# ------------------------------------------------------------------------------ the config schemas


# The config keys each schema file validates, as rtsa.configcheck finds them from the file names
# (config.schema.yaml the whole config, <section>, demo_<section>, data_<section>.schema.yaml).
SCHEMA_FILES = sorted(SCHEMA_DIR.glob("*.schema.yaml"))
SCHEMA_KEYS = {path.name: keys for path, keys in rtsa.configcheck.schema_sections(SCHEMA_DIR)}


def test_every_schema_file_is_validated_by_the_workflow(parsed):
    assert SCHEMA_FILES and set(SCHEMA_KEYS) == {p.name for p in SCHEMA_FILES}
    assert {p.relative_to(ROOT).as_posix() for p in SCHEMA_FILES} - parsed.schemas == set()


@pytest.mark.parametrize("schema", SCHEMA_FILES, ids=lambda p: p.name)
def test_repository_config_is_valid_against_the_schema(schema):
    keys = SCHEMA_KEYS[schema.name]
    data = load_config()
    for key in keys:
        assert key in data, f"config.yaml has no {'.'.join(keys)} for {schema.name}"
        data = data[key]
    snakemake.utils.validate(copy.deepcopy(data), str(schema))


def test_schema_files_are_found_by_their_names(tmp_path):
    for name in ("config", "geometry", "demo_geometry", "data_msk"):
        (tmp_path / f"{name}.schema.yaml").write_text("{}")
    assert rtsa.configcheck.schema_sections(tmp_path) == [
        (tmp_path / "config.schema.yaml", ()), (tmp_path / "data_msk.schema.yaml", ("data", "msk")),
        (tmp_path / "demo_geometry.schema.yaml", ("demo", "geometry")), (tmp_path / "geometry.schema.yaml", ("geometry",))]


# ------------------------------------------------------------------ each package's public face
# A package of rtsa (rtsa.geometry, rtsa.msk, ...; a top-level module such as rtsa.errors is its
# own) is used by the others and by the workflow only through its public names: those its
# __init__ lists in __all__ (docs/architecture.md, "What each stage exports"). Within a package
# any module may use any other.
SCRIPTS = ROOT / "workflow" / "scripts"
RULES = ROOT / "workflow" / "rules"
# The demo generator (rtsa.demo, workflow/scripts/demo_*.py) is restructured by its own work
# (the layers above): its own imports are not checked here, and the files allowed to use it
# (test_no_module_below_the_demo_imports_it) may import its modules (rtsa.demo.targets,
# rtsa.demo.generate) until it has a public face.
UNCHECKED_WHILE_RESTRUCTURED = {"importers": ("src/rtsa/demo/", "workflow/scripts/demo_"), "imported": ("rtsa.demo",)}


def _package(module: str) -> str:
    """The rtsa package a module belongs to: rtsa.geometry for rtsa.geometry.shoulder; a
    top-level module (rtsa.errors) is its own package."""
    return ".".join(module.split(".")[:2])


def _is_module(dotted: str) -> bool:
    path = ROOT / "src" / Path(*dotted.split("."))
    return path.with_suffix(".py").is_file() or (path / "__init__.py").is_file()


def _is_stage_package(dotted: str) -> bool:
    return (ROOT / "src" / Path(*dotted.split(".")) / "__init__.py").is_file() and dotted.count(".") == 1


def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


@dataclass(frozen=True)
class CodeFile:
    where: str  # path relative to the checkout
    package: str  # the rtsa package of the file ("" for the workflow's scripts and rules)
    tree: ast.AST


def _code_files(rules: bool = False) -> list[CodeFile]:
    out = [CodeFile(p.relative_to(ROOT).as_posix(), _package(_module_name(p)), ast.parse(p.read_text()))
           for p in sorted(SRC.rglob("*.py"))]
    out += [CodeFile(p.relative_to(ROOT).as_posix(), "", ast.parse(p.read_text())) for p in sorted(SCRIPTS.glob("*.py"))]
    if rules:  # the Python import lines of the Snakefile and the rule files
        for p in [ROOT / "Snakefile", *sorted(RULES.glob("*.smk"))]:
            lines = [line for line in p.read_text().splitlines() if line.startswith(("from rtsa", "import rtsa"))]
            out.append(CodeFile(p.relative_to(ROOT).as_posix(), "", ast.parse("\n".join(lines))))
    return [f for f in out if not f.where.startswith(UNCHECKED_WHILE_RESTRUCTURED["importers"])]


def _other(file: CodeFile, module: str) -> bool:
    """``module`` is an rtsa module of another package than the file's (and not exempted)."""
    return (module.split(".")[0] == "rtsa" and module != "rtsa" and _package(module) != file.package
            and not module.startswith(UNCHECKED_WHILE_RESTRUCTURED["imported"]))


def _module_aliases(tree) -> dict[str, str]:
    """Names bound to rtsa modules anywhere in a file: ``import rtsa.x.y`` (binds rtsa),
    ``import rtsa.x.y as m``, ``from rtsa.x import y`` where y is a module."""
    out = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name.split(".")[0] == "rtsa":
                    out[a.asname or "rtsa"] = a.name if a.asname else "rtsa"
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "rtsa":
            for a in node.names:
                if _is_module(f"{node.module}.{a.name}"):
                    out[a.asname or a.name] = f"{node.module}.{a.name}"
    return out


def _module_of(node, aliases) -> str | None:
    """The rtsa module an expression (a name or an attribute chain) refers to, or None."""
    if isinstance(node, ast.Name):
        return aliases.get(node.id)
    if isinstance(node, ast.Attribute):
        base = _module_of(node.value, aliases)
        if base is not None and _is_module(f"{base}.{node.attr}"):
            return f"{base}.{node.attr}"
    return None


def private_uses(files) -> list[str]:
    """Private names (one leading underscore) of another package's modules, imported or used as
    attributes (also by getattr with a literal name), and private modules of another package."""
    found = []
    for f in files:
        aliases = _module_aliases(f.tree)
        for node in ast.walk(f.tree):
            if isinstance(node, ast.ImportFrom) and node.module and _other(f, node.module):
                found += [f"{f.where}:{node.lineno} from {node.module} import {a.name}" for a in node.names
                          if _private(a.name) or any(_private(p) for p in node.module.split("."))]
            elif isinstance(node, ast.Import):
                found += [f"{f.where}:{node.lineno} import {a.name}" for a in node.names
                          if _other(f, a.name) and any(_private(p) for p in a.name.split("."))]
            elif isinstance(node, ast.Attribute) and _private(node.attr):
                mod = _module_of(node.value, aliases)
                if mod is not None and _other(f, mod):
                    found.append(f"{f.where}:{node.lineno} {mod}.{node.attr}")
            elif (isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "getattr"
                  and len(node.args) >= 2 and isinstance(node.args[1], ast.Constant)
                  and isinstance(node.args[1].value, str) and _private(node.args[1].value)):
                mod = _module_of(node.args[0], aliases)
                if mod is not None and _other(f, mod):
                    found.append(f"{f.where}:{node.lineno} getattr({mod}, {node.args[1].value!r})")
    return found


def module_patches(files) -> list[str]:
    """setattr / delattr on another package's module, and assignments to (or deletions of) its
    attributes: a run-time swap of its functions."""
    found = []
    for f in files:
        aliases = _module_aliases(f.tree)
        for node in ast.walk(f.tree):
            targets = []
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in ("setattr", "delattr")
                    and node.args):
                targets = [node.args[0]]
            elif isinstance(node, (ast.Assign, ast.AugAssign, ast.AnnAssign, ast.Delete)):
                tt = node.targets if isinstance(node, (ast.Assign, ast.Delete)) else [node.target]
                targets = [t.value for t in tt if isinstance(t, ast.Attribute)]
            for t in targets:
                mod = _module_of(t, aliases)
                if mod is not None and _other(f, mod):
                    found.append(f"{f.where}:{node.lineno} changes {mod}")
    return found


def _public_names(package: str) -> set[str]:
    import importlib

    return set(importlib.import_module(package).__all__)


def face_bypasses(files) -> list[str]:
    """Imports from another stage package that do not go through its public names: a module
    below the package (``from rtsa.geometry.shoulder import ...``, ``import rtsa.geometry.shoulder``)
    or a name its ``__all__`` does not list."""
    found = []
    for f in files:
        for node in ast.walk(f.tree):
            if isinstance(node, ast.ImportFrom) and node.module and _other(f, node.module):
                pkg = _package(node.module)
                if not _is_stage_package(pkg):
                    continue  # a top-level module (rtsa.errors): its private names are checked above
                if node.module != pkg:
                    found.append(f"{f.where}:{node.lineno} from {node.module} import ...")
                    continue
                found += [f"{f.where}:{node.lineno} {pkg}.{a.name} is not in its __all__" for a in node.names
                          if a.name not in _public_names(pkg)]
            elif isinstance(node, ast.Import):
                found += [f"{f.where}:{node.lineno} import {a.name}" for a in node.names
                          if _other(f, a.name) and _is_stage_package(_package(a.name)) and a.name != _package(a.name)]
    return found


def test_no_private_name_of_another_package_is_used():
    assert private_uses(_code_files()) == []


def test_no_module_of_another_package_is_patched():
    assert module_patches(_code_files()) == []


def test_packages_are_used_through_their_public_names():
    assert face_bypasses(_code_files(rules=True)) == []


STAGE_PACKAGES = sorted(p.name for p in SRC.iterdir() if (p / "__init__.py").is_file() and p.name != "demo")


@pytest.mark.parametrize("name", STAGE_PACKAGES)
def test_each_package_names_its_api(name):
    """A docstring, an ``__all__`` whose every name resolves, and no name that hides a submodule."""
    import importlib

    pkg = importlib.import_module(f"rtsa.{name}")
    assert pkg.__doc__ and len(pkg.__doc__.split()) >= 20
    assert pkg.__all__ and len(set(pkg.__all__)) == len(pkg.__all__)
    modules = {p.stem for p in (SRC / name).glob("*.py")} - {"__init__"}
    for public in pkg.__all__:
        value = getattr(pkg, public)
        assert public not in modules or getattr(value, "__name__", "") == f"rtsa.{name}.{public}", public


BAD_CODE = '''
import rtsa.geometry.shoulder as shoulder_mod
from rtsa.geometry import shoulder
from rtsa.geometry.fitting import _starts
import rtsa.geometry.fitting


def run():
    shoulder._fit_preop(1, 2)
    rtsa.geometry.fitting._SHARED.append({})
    getattr(shoulder_mod, "_magnifications")()
    setattr(shoulder_mod, "scan_humerus", None)
    shoulder.fit_clavicle = None
'''


def test_the_face_checks_catch_private_uses_and_patches():
    bad = [CodeFile("src/rtsa/verification/bad.py", "rtsa.verification", ast.parse(BAD_CODE))]
    assert len(private_uses(bad)) == 4  # _starts, _fit_preop, _SHARED, getattr(..., "_magnifications")
    assert len(module_patches(bad)) == 2
    assert len(face_bypasses(bad)) == 4  # both imports of shoulder (a module not in __all__) and of fitting
    inside = [CodeFile("src/rtsa/geometry/ok.py", "rtsa.geometry", ast.parse(BAD_CODE))]
    assert private_uses(inside) == module_patches(inside) == face_bypasses(inside) == []


# ------------------------------------------------------------------------------ one vocabulary
# The names of the muscle models, motions and modes are written once (rtsa.msk.vocabulary); the
# schemas, which cannot import them, list the same names.
def _lists(node, key):
    if isinstance(node, dict):
        if isinstance(node.get(key), list):
            yield node[key]
        for value in node.values():
            yield from _lists(value, key)
    elif isinstance(node, list):
        for value in node:
            yield from _lists(value, key)


def test_the_schemas_name_the_models_and_motions_of_the_vocabulary():
    import yaml

    from rtsa.msk import MODELS, MOTIONS

    schemas = [yaml.safe_load((SCHEMA_DIR / f"{name}.schema.yaml").read_text()) for name in ("msk", "surgery")]
    enums = [e for schema in schemas for e in _lists(schema, "enum")]
    required = [r for schema in schemas for r in _lists(schema, "required")]
    models = [e for e in enums if set(e) & set(MODELS)]
    motions = [e for e in enums + required if set(e) & set(MOTIONS)]
    assert len(models) == 4 and all(tuple(e) == MODELS for e in models)
    assert len(motions) >= 3 and all(tuple(e) == MOTIONS for e in motions)


def test_labels_and_colours_are_keyed_by_the_vocabulary():
    from rtsa.msk import vocabulary as V

    for table in (V.MODEL_LABELS, V.MODEL_NAMES, V.MODEL_COLOURS):
        assert tuple(table) == V.MODELS
    assert tuple(V.MODE_LINESTYLES) == V.MODES
    assert (V.ABDUCTION, V.FLEXION, V.SHRUG) == V.MOTIONS and (V.ACTIVE, V.PASSIVE) == V.MODES


# ------------------------------------------------------------------------------ rules that only declare
# A stage's rule file reads its own stage's targets module, the config and the helpers of
# common.smk (rtsa.resources, rtsa.source among them), never the globals of another rule file nor
# another stage's targets module (docs/architecture.md, "Where each kind of code lives").
RULE_TARGETS = {"demo.smk": "demo_targets", "magnification.smk": "magnification_targets",
                "geometry.smk": "geometry_targets", "verification.smk": "verification_targets",
                "cohort.smk": "cohort_targets", "msk.smk": "msk_targets", "surgery.smk": "surgery_targets",
                "uncertainty.smk": "uncertainty_targets", "patients.smk": "patients_targets",
                "figures.smk": "figure_registry",
                "report.smk": "report_targets"}


def _globals_of(text: str) -> set[str]:
    """The names a rule file binds at its top level (assignments, defs, imports)."""
    names = set(re.findall(r"^([A-Za-z_]\w*)\s*=", text, re.M)) | set(re.findall(r"^def (\w+)", text, re.M))
    names |= set(re.findall(r"^(?:from \S+ )?import .* as (\w+)$", text, re.M))
    return names


def rule_file_reads(rules_dir: Path) -> dict[str, list[str]]:
    """Per rule file, the other rule files' globals and the other stages' targets modules it names."""
    texts = {p.name: p.read_text() for p in sorted(rules_dir.glob("*.smk"))}
    own = {name: _globals_of(text) for name, text in texts.items()}
    aliases = set(RULE_TARGETS.values())
    found = {}
    for name, text in texts.items():
        if name == "common.smk":
            continue
        code = "\n".join(line.split("#", 1)[0] for line in text.splitlines())
        words = set(re.findall(r"(?<![.\w])[A-Za-z_]\w*", code))  # names, not attributes
        foreign = {w for other, names in own.items() if other not in (name, "common.smk") for w in names} - own[name]
        targets = (aliases - {RULE_TARGETS.get(name)}) - own[name]
        found[name] = sorted(words & (foreign | targets))
    return {k: v for k, v in found.items() if v}


def test_rule_files_read_their_own_targets_and_the_common_helpers():
    assert set(RULE_TARGETS) == {p.name for p in RULES.glob("*.smk")} - {"common.smk"}
    assert rule_file_reads(RULES) == {}


def test_the_rule_file_check_catches_a_foreign_read(tmp_path):
    for p in RULES.glob("*.smk"):
        (tmp_path / p.name).write_text(p.read_text())
    with (tmp_path / "cohort.smk").open("a") as f:
        f.write("\nX = MSK_CFG['models'] + geometry_targets.outputs(config)\n")
    assert rule_file_reads(tmp_path) == {"cohort.smk": ["MSK_CFG", "geometry_targets"]}
