"""Rules of the house that a refactoring could break silently."""

from __future__ import annotations

import ast

from conftest import ROOT

SRC = ROOT / "src" / "rtsa"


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
    # analysis modules may not open the demo's ground truth; the demo generator writes it
    # and validation functions compare with it.
    allowed_dirs = {"demo"}
    offenders = []
    for p in SRC.rglob("*.py"):
        if p.parent.name in allowed_dirs:
            continue
        if "ground_truth.tsv" in p.read_text():
            offenders.append(p.relative_to(ROOT).as_posix())
    assert offenders == []


def test_rules_declare_log_and_benchmark():
    text = "\n".join(p.read_text() for p in (ROOT / "workflow" / "rules").glob("*.smk"))
    blocks = [b for b in text.split("\nrule ")[1:]]
    missing = []
    for block in blocks:
        name = block.split(":")[0].strip()
        body = block.split("\nrule ")[0]
        if name in {"all", "figures"}:  # target rules run nothing; local rules log as the others
            continue
        if "log:" not in body or "benchmark:" not in body:
            missing.append(name)
    assert missing == []
