"""docs/architecture.md names what the code has: every module of src/rtsa in its "Modules" list
(one line each, saying what it is for) and every public name of a package (its ``__all__``) in the
row of "What each stage exports"."""

from __future__ import annotations

import importlib
import re

import pytest

from conftest import ROOT

SRC = ROOT / "src" / "rtsa"
DOC = ROOT / "docs" / "architecture.md"
ROW = re.compile(r"^\| `(rtsa(?:\.\w+)*)` \| (.*?) *\|$")


def _section(text: str, title: str) -> str:
    part = text.split(f"\n## {title}\n", 1)
    assert len(part) == 2, f"docs/architecture.md has no section '## {title}'"
    return part[1].split("\n## ", 1)[0]


def _rows(section: str) -> dict[str, str]:
    """`module` -> the text of its table row."""
    return {m.group(1): m.group(2) for m in map(ROW.match, section.splitlines()) if m}


def modules() -> list[str]:
    out = []
    for p in sorted(SRC.rglob("*.py")):
        rel = p.relative_to(SRC.parent).with_suffix("")
        out.append(".".join(rel.parts[:-1] if rel.name == "__init__" else rel.parts))
    return out


def module_list_problems(doc: str) -> list[str]:
    rows = _rows(_section(doc, "Modules"))
    have = modules()
    problems = [f"{m}: not in the list (add a row `| \\`{m}\\` | what it is for |`)" for m in have if m not in rows]
    problems += [f"{m}: listed but no such module" for m in rows if m not in have]
    problems += [f"{m}: no text saying what it is for" for m, text in rows.items() if len(text.split()) < 2]
    return problems


def test_every_module_is_in_the_module_list():
    problems = module_list_problems(DOC.read_text())
    assert problems == [], "docs/architecture.md, '## Modules':\n" + "\n".join(problems)


def _packages_with_api() -> list[str]:
    return [f"rtsa.{p.name}" for p in sorted(SRC.iterdir())
            if (p / "__init__.py").is_file() and hasattr(importlib.import_module(f"rtsa.{p.name}"), "__all__")]


@pytest.mark.parametrize("package", _packages_with_api())
def test_the_exports_table_names_the_public_names(package):
    # the table's column: "exports (besides its `targets` module)"
    row = _rows(_section(DOC.read_text(), "What each stage exports")).get(package)
    assert row is not None, f"docs/architecture.md, 'What each stage exports': no row for {package}"
    missing = [n for n in importlib.import_module(package).__all__ if n != "targets" and f"`{n}`" not in row]
    assert missing == [], f"docs/architecture.md, 'What each stage exports', {package}: {missing} not named"


def test_the_module_list_check_names_what_is_missing():
    doc = DOC.read_text().replace("| `rtsa.geometry.mesh` | ", "| `rtsa.geometry.mush` | ").replace(
        "| `rtsa.io.fiji` | Fiji multi-point CSVs |", "| `rtsa.io.fiji` | Fiji |")
    assert module_list_problems(doc) == [
        "rtsa.geometry.mesh: not in the list (add a row `| \\`rtsa.geometry.mesh\\` | what it is for |`)",
        "rtsa.geometry.mush: listed but no such module", "rtsa.io.fiji: no text saying what it is for"]
