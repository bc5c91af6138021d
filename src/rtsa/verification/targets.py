"""File names and targets of stage 3: virtual surgeries (Tab. 2) and sensitivity analyses
(Tab. 3-7), workflow/rules/verification.smk."""

from __future__ import annotations

from rtsa.verification.sensitivity import ANALYSES

VERIFICATION = "results/verification"
SENSITIVITY = "results/sensitivity"
VER_SELECTION = f"{VERIFICATION}/selection.tsv"
VER_SHOULDER = VERIFICATION + "/shoulders/{shoulder}.json"
VIRTUAL_SURGERY = f"{VERIFICATION}/virtual_surgery.tsv"
SENS_SELECTION = f"{SENSITIVITY}/selection.tsv"
SENS_CELLS = SENSITIVITY + "/cells/{analysis}/{shoulder}.tsv"
SENS_LONG = SENSITIVITY + "/{analysis}.tsv"
SENS_TABLE = SENSITIVITY + "/{analysis}_table.tsv"
CACHE_CHECK = f"{SENSITIVITY}/cache_check.tsv"


def analyses(config) -> list[str]:
    """The analyses of Tab. 3-7 this configuration runs, in the thesis's order."""
    chosen = set(config["sensitivity"]["analyses"])
    return [a for a in ANALYSES if a in chosen]


def outputs(config) -> list[str]:
    return [VIRTUAL_SURGERY] + [p.format(analysis=a) for a in analyses(config) for p in (SENS_LONG, SENS_TABLE)]
