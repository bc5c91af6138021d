"""The packages of rtsa in layers (docs/architecture.md, "Layers" and "Stages"): a module imports
only its own package and the packages of lower layers, at the top of the file or inside a
function; the packages' import graph has no circle; no module grows past 800 lines."""

from __future__ import annotations

import ast
import functools
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from conftest import ROOT

SRC = ROOT / "src" / "rtsa"

# Bottom to top. A package (rtsa.geometry; a top-level module such as rtsa.errors is its own) may
# import the packages of the layers below its own, never one of its own layer or above. The stages
# are in data-flow order (rtsa.report.tables.STAGES, the Snakefile's includes).
# Not seen by this static check: the imports by name at run time, all from above: the report's
# table registry (rtsa.report.tables) and the config check (rtsa.configcheck.stage_targets) import
# every stage's targets module, rtsa.exports.public a package's own submodules.
LAYERS: list[tuple[str, set[str]]] = [
    ("the base: imports nothing of the package", {"rtsa", "rtsa.source", "rtsa.errors", "rtsa.exports",
                                                   "rtsa.lines", "rtsa.runlog"}),
    ("shared code", {"rtsa.plausibility", "rtsa.io", "rtsa.stats"}),
    ("stage 1, magnification", {"rtsa.magnification"}),
    ("stage 2, geometry (reads the magnification statistics)", {"rtsa.geometry"}),
    ("stage 3, verification", {"rtsa.verification"}),
    ("stage 4, cohort", {"rtsa.cohort"}),
    ("stage 5, msk", {"rtsa.msk"}),
    ("stage 6, surgery", {"rtsa.surgery"}),
    ("uncertainty (on demand)", {"rtsa.uncertainty"}),
    ("patients (each shoulder's own RTSA; reads geometry, msk, surgery)", {"rtsa.patients"}),
    ("figures", {"rtsa.figures"}),
    ("document", {"rtsa.report"}),
    ("the workflow's helpers (the config check, the rules' resources)", {"rtsa.configcheck", "rtsa.resources"}),
    ("the demo generator, on top", {"rtsa.demo"}),
]
LAYER = {package: (i, name) for i, (name, packages) in enumerate(LAYERS) for package in packages}

MAX_LINES = 800
# Modules allowed above MAX_LINES until they are split, each with its size cap (its length when it
# was listed), so that it cannot grow: {"src/rtsa/x/y.py": 912}. None now.
OVERSIZED: dict[str, int] = {}


@dataclass(frozen=True)
class Module:
    name: str  # rtsa.io.tables
    where: str  # src/rtsa/io/tables.py
    tree: ast.AST


def _module_name(path: Path) -> str:
    rel = path.relative_to(SRC.parent).with_suffix("")
    return ".".join(rel.parts[:-1] if rel.name == "__init__" else rel.parts)


@functools.cache
def package_modules() -> tuple[Module, ...]:
    return tuple(Module(_module_name(p), p.relative_to(ROOT).as_posix(), ast.parse(p.read_text()))
                 for p in sorted(SRC.rglob("*.py")))


def package_of(module: str) -> str:
    return ".".join(module.split(".")[:2])


def _exists(module: str) -> bool:
    path = SRC.parent.joinpath(*module.split("."))
    return path.with_suffix(".py").is_file() or (path / "__init__.py").is_file()


def rtsa_imports(module: Module) -> Iterator[tuple[int, str, str]]:
    """(line, statement, imported rtsa module) of every import of ``module``, at the top or in a
    function; ``from rtsa import figures`` imports rtsa.figures, relative imports are resolved."""
    is_package = module.where.endswith("__init__.py")
    for node in ast.walk(module.tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name.split(".")[0] == "rtsa":
                    yield node.lineno, ast.unparse(node), a.name
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = module.name.split(".")[: len(module.name.split(".")) - node.level + is_package]
                base = ".".join(parts + ([node.module] if node.module else []))
            if base.split(".")[0] != "rtsa":
                continue
            for a in node.names:
                sub = f"{base}.{a.name}"
                yield node.lineno, ast.unparse(node), sub if _exists(sub) else base


def layer_violations(modules) -> list[str]:
    """Every import of a package of the same or a higher layer, and every package not in LAYERS."""
    found = []
    for m in modules:
        own = package_of(m.name)
        if own not in LAYER:
            found.append(f"{m.where}: {own} is in no layer of LAYERS")
            continue
        for line, statement, imported in rtsa_imports(m):
            other = package_of(imported)
            if other == own:
                continue
            if other not in LAYER:
                found.append(f"{m.where}:{line} `{statement}`: {other} is in no layer of LAYERS")
            elif LAYER[other][0] >= LAYER[own][0]:
                found.append(f"{m.where}:{line} `{statement}`: {own} (layer {LAYER[own][0]}, {LAYER[own][1]}) "
                             f"may not import {other} (layer {LAYER[other][0]}, {LAYER[other][1]})")
    return found


def package_graph(modules) -> dict[str, dict[str, list[str]]]:
    """package -> imported package -> the imports (``where:line``) that make the edge."""
    graph: dict[str, dict[str, list[str]]] = {}
    for m in modules:
        own = package_of(m.name)
        graph.setdefault(own, {})
        for line, _, imported in rtsa_imports(m):
            if package_of(imported) != own:
                graph[own].setdefault(package_of(imported), []).append(f"{m.where}:{line}")
    return graph


def import_circles(graph: dict[str, dict[str, list[str]]]) -> list[str]:
    """Each circle of the package graph once, with one import that makes each of its edges."""
    circles, done = [], set()

    def visit(package, path):
        if package in path:
            circle = path[path.index(package):] + [package]
            circles.append(" -> ".join(f"{a} ({graph[a][b][0]})" for a, b in zip(circle, circle[1:])) + f" -> {package}")
            return
        if package in done:
            return
        for dep in sorted(graph.get(package, {})):
            visit(dep, path + [package])
        done.add(package)

    for package in sorted(graph):
        visit(package, [])
    return circles


def test_every_package_is_in_one_layer():
    packages = {package_of(m.name) for m in package_modules()}
    listed = [p for _, ps in LAYERS for p in ps]
    assert len(listed) == len(set(listed)), "a package in two layers"
    assert sorted(packages - set(listed)) == [] and sorted(set(listed) - packages) == []


def test_packages_import_only_lower_layers():
    modules = package_modules()
    assert sum(1 for m in modules for _ in rtsa_imports(m)) > 200  # the walk sees the imports
    violations = layer_violations(modules)
    assert violations == [], "imports against the layers (tests/test_package_layers.py LAYERS):\n" + "\n".join(
        violations)


def test_the_package_import_graph_has_no_circle():
    graph = package_graph(package_modules())
    assert len(graph) == len(LAYER) and sum(map(len, graph.values())) > 30
    circles = import_circles(graph)
    assert circles == [], "import circles between packages:\n" + "\n".join(circles)


BAD_IMPORTS = {
    "rtsa.io.tables": "import numpy\n\ndef f():\n    from rtsa import figures\n    return figures\n",
    "rtsa.msk.stage": "from rtsa.surgery import register_edits\nfrom rtsa.msk import vocabulary\n",
    "rtsa.geometry.pipeline": "from . import mesh\nfrom ..cohort import targets\n",
}


def test_the_layer_checks_catch_an_upward_import_and_a_circle():
    bad = [Module(name, "src/" + name.replace(".", "/") + ".py", ast.parse(code)) for name, code in BAD_IMPORTS.items()]
    assert layer_violations(bad) == [
        "src/rtsa/io/tables.py:4 `from rtsa import figures`: rtsa.io (layer 1, shared code) may not import "
        "rtsa.figures (layer 10, figures)",
        "src/rtsa/msk/stage.py:1 `from rtsa.surgery import register_edits`: rtsa.msk (layer 6, stage 5, msk) may not "
        "import rtsa.surgery (layer 7, stage 6, surgery)",
        "src/rtsa/geometry/pipeline.py:2 `from ..cohort import targets`: rtsa.geometry (layer 3, stage 2, geometry "
        "(reads the magnification statistics)) may not import rtsa.cohort (layer 5, stage 4, cohort)"]
    for module, edge in zip(bad, ["rtsa.io (src/rtsa/io/tables.py:4) -> rtsa.figures",
                                  "rtsa.msk (src/rtsa/msk/stage.py:1) -> rtsa.surgery"]):
        circles = import_circles(package_graph([*package_modules(), module]))
        assert any(edge in c for c in circles), circles


def _sizes() -> dict[str, int]:
    files = [*SRC.rglob("*.py"), *(ROOT / "workflow" / "scripts").glob("*.py"), *(ROOT / "tools").rglob("*.py")]
    return {p.relative_to(ROOT).as_posix(): len(p.read_text().splitlines()) for p in files}


def test_no_module_grows_past_800_lines():
    sizes = _sizes()
    over = {where: n for where, n in sizes.items() if n > OVERSIZED.get(where, MAX_LINES)}
    assert over == {}, f"modules over {MAX_LINES} lines (or over their cap in OVERSIZED): split them"
    shrunk = {where: sizes.get(where) for where in OVERSIZED if sizes.get(where, 0) <= MAX_LINES}
    assert shrunk == {}, "no longer over the limit: remove from OVERSIZED"

