"""The interval of a shoulder's load from the interval of its geometry (docs/patients.md,
"Intervals"): the shoulder's state solved at every corner of the box its four measured numbers'
intervals span (results/uncertainty/cohort.tsv: ``{component}_lo`` / ``_hi``), the load's
interval the smallest and largest load over the corners and the exact solve.

Corners, not the Monte Carlo draws: the geometry chapter's interval adds the method's own error
(uncertainty.method_error) to the draws' scatter, which no single draw carries; and over a box a
few millimetres wide the load is assumed monotone in each number, so that its extremes lie at
corners (an interior extreme would be missed; not checked): 16 solves per shoulder against one per
draw."""

from __future__ import annotations

import itertools
from collections.abc import Callable

import numpy as np
import pandas as pd

from rtsa.errors import InputDataError
from rtsa.patients.solve import PARAMETERS

KEYS = ["shoulder_id", "motion", "angle_deg", "mode"]
METHOD = "corners of the geometry interval"


def geometry_box(row: pd.Series, path=None) -> dict[str, tuple[float, float]]:
    """(lo, hi) of each of the four numbers from the shoulder's row of the uncertainty cohort table."""
    out = {}
    for p in PARAMETERS:
        lo, hi = row.get(f"{p}_lo", np.nan), row.get(f"{p}_hi", np.nan)
        if not (np.isfinite(lo) and np.isfinite(hi)):
            raise InputDataError(path or "uncertainty cohort", f"{row.get('shoulder_id')}: no interval of {p}")
        out[p] = (float(min(lo, hi)), float(max(lo, hi)))
    return out


def corners(box: dict[str, tuple[float, float]]) -> list[dict[str, float]]:
    """Every corner of the box (2^4 parameter sets)."""
    return [dict(zip(PARAMETERS, c)) for c in itertools.product(*(box[p] for p in PARAMETERS))]


def corner_interval(shoulder: str, exact: pd.DataFrame, box: dict[str, tuple[float, float]],
                    solve: Callable[[dict[str, float]], pd.DataFrame]) -> pd.DataFrame:
    """Per posture and mode the smallest and largest load over the box's corners and the exact
    solve (``exact``: the shoulder's load table); ``solve(params)`` gives the load table of one
    parameter set (motion, angle_deg, mode, R_N)."""
    parts = [exact[["motion", "angle_deg", "mode", "R_N"]]]
    for params in corners(box):
        parts.append(solve(params)[["motion", "angle_deg", "mode", "R_N"]])
    allr = pd.concat(parts, ignore_index=True)
    out = allr.groupby(["motion", "angle_deg", "mode"], sort=True)["R_N"].agg(R_lo_N="min", R_hi_N="max").reset_index()
    out.insert(0, "shoulder_id", shoulder)
    out["corners"] = len(parts) - 1
    out["interval"] = METHOD
    return out
