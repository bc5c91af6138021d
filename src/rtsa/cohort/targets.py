"""File names and targets of the cohort-statistics stage (workflow/rules/cohort.smk)."""

from __future__ import annotations

from rtsa.geometry import targets as geometry

DIR = "results/cohort"
INPUT = geometry.COHORT  # the geometry stage's cohort table (contract in docs/cohort.md)
STATISTICS = f"{DIR}/statistics.tsv"
TUKEY_INDICATION = f"{DIR}/tukey_indication.tsv"
TUKEY_SURGEON = f"{DIR}/tukey_surgeon.tsv"
CORRELATIONS = f"{DIR}/correlations.tsv"
FIT_LINES = f"{DIR}/fit_lines.tsv"


def outputs(config) -> list[str]:
    return [STATISTICS, TUKEY_INDICATION, TUKEY_SURGEON, CORRELATIONS]
