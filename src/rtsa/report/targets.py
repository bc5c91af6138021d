"""File names of the document stage (workflow/rules/report.smk)."""

from __future__ import annotations

from rtsa.io import INT, STR, Table

DIR = "results/report"
HTML = f"{DIR}/dissertation.html"
PDF = f"{DIR}/dissertation.pdf"
# SHA-256 and size of every raw input file: the reproducibility record beside the document,
# which shows them per folder (report.raw_inputs_depth)
RAW_INPUTS = Table(f"{DIR}/raw_inputs.tsv", "raw input file: its size, SHA-256 and the folder the document lists it "
                   "under", {"file": STR, "bytes": INT, "sha256": STR, "folder": STR})


def outputs(config) -> list[str]:
    return [HTML, RAW_INPUTS] + ([PDF] if config["report"]["pdf"] else [])
