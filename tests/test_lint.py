"""The Python code passes ruff with the project's configuration ([tool.ruff] in pyproject.toml,
workflow/scripts/ruff.toml for the scripts' `snakemake` object); the rule files and the Snakefile
are formatted as snakefmt formats them ([tool.snakefmt] in pyproject.toml). Snakemake lints them
itself: tests/test_architecture.py, test_lint_reports_only_the_conda_environment."""

from __future__ import annotations

import subprocess
import sys

from conftest import ROOT

LINTED = ("src", "tests", "workflow/scripts", "tools")


def ruff(*args: str, stdin: str | None = None) -> subprocess.CompletedProcess:
    # ruff is pinned in requirements.txt; run from the checkout so that it finds its configuration
    return subprocess.run([sys.executable, "-m", "ruff", "check", "--no-cache", "--output-format", "concise", *args],
                          cwd=ROOT, input=stdin, capture_output=True, text=True, timeout=120)


def test_the_code_passes_ruff():
    run = ruff(*LINTED)
    findings = [line for line in run.stdout.splitlines() if line and not line.startswith(("Found ", "["))]
    assert run.returncode == 0 and not run.stderr.strip(), "ruff check " + " ".join(LINTED) + ":\n" + (
        "\n".join(findings) or run.stderr)


PROBE = "import os\n\n\ndef f():\n    return snakemake.input\n"


def test_the_configuration_flags_unused_imports_and_undefined_names():
    # the code of the package (and the tests, tools) has no `snakemake` builtin; a script has
    in_package = ruff("--stdin-filename", "src/rtsa/probe.py", "-", stdin=PROBE)
    assert in_package.returncode == 1
    assert "F401" in in_package.stdout and "F821" in in_package.stdout, in_package.stdout + in_package.stderr
    in_script = ruff("--stdin-filename", "workflow/scripts/probe.py", "-", stdin=PROBE)
    assert "F401" in in_script.stdout and "F821" not in in_script.stdout, in_script.stdout + in_script.stderr


def test_the_rule_files_are_formatted_as_snakefmt_formats_them():
    # snakefmt is pinned in requirements.txt; --check exits 1 when a file would change, --diff says how
    run = subprocess.run([sys.executable, "-m", "snakefmt", "--check", "--diff", "Snakefile", "workflow/"], cwd=ROOT,
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, "snakefmt --check Snakefile workflow/ (run `snakefmt Snakefile workflow/` to format):\n" + (
        run.stdout[-4000:] + run.stderr[-2000:])
