"""Plausibility ranges of input values (config ``plausibility``, docs/reliability.md).

A value that is there and numeric can still be wrong by a unit or a sign: a height in metres, a
weight typed negative, points exported in mm instead of pixels (a magnification of -84 %),
kinematics in degrees in a file whose header says radians. Every such value is checked against a
range a clinician accepts. Outside it, a reading, an image or a shoulder becomes a recorded
exclusion whose reason names the value and the range (:func:`range_problem`), or - for the
kinematics, where no exclusion is possible - the run stops naming the file and the column
(:func:`check_coordinates`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rtsa.errors import InputDataError

# sheet column -> (plausibility key, words, unit)
COVARIATES = {
    "height_cm": ("height_cm", "height", "cm"),
    "weight_kg": ("weight_kg", "weight", "kg"),
    "age": ("age_years", "age", "years"),
    "age_years": ("age_years", "age", "years"),
}
#: the ranges of config ``plausibility`` ([low, high]; rtsa.configcheck checks their order)
RANGE_KEYS = ("magnification_pct", "height_cm", "weight_kg", "age_years", "image_field_mm")


def range_problem(label: str, value: float, rng, unit: str, key: str) -> str | None:
    """None if ``value`` lies in ``rng`` = [low, high], else the reason (value, range, config key)."""
    lo, hi = float(rng[0]), float(rng[1])
    if np.isfinite(value) and lo <= value <= hi:
        return None
    return (f"{label} {value:g} {unit} outside the plausible range {lo:g} to {hi:g} {unit} "
            f"(config plausibility.{key})")


def covariate_problem(row: dict, plausibility: dict) -> str | None:
    """The first documented covariate of a sheet row (height, weight, age) outside its range."""
    for col, (key, label, unit) in COVARIATES.items():
        value = row.get(col)
        if value is None or value != value:  # absent column or not documented (NaN): handled elsewhere
            continue
        why = range_problem(label, float(value), plausibility[key], unit, key)
        if why:
            return why
    return None


def points_outside_image(xy_px, rows: int, columns: int) -> str | None:
    """None if every (X = column, Y = row) point lies inside the image, else the reason."""
    xy = np.atleast_2d(np.asarray(xy_px, dtype=float))
    out = (xy[:, 0] < 0) | (xy[:, 0] > columns) | (xy[:, 1] < 0) | (xy[:, 1] > rows)
    if not out.any():
        return None
    k = int(out.argmax())
    return (f"point {k + 1} (X {xy[k, 0]:g}, Y {xy[k, 1]:g}) lies outside the image of {columns} x {rows} "
            f"pixels (coordinates must be pixels)")


def check_coordinates(path, names, values_rad, ranges_rad: dict, rotational: dict, margin_deg: float) -> None:
    """Kinematics: every rotational coordinate within the model's range widened by ``margin_deg``
    (values and ranges in radians, after the file's inDegrees conversion); else InputDataError
    naming the file and the column."""
    values = np.atleast_2d(np.asarray(values_rad, dtype=float))
    margin = np.radians(margin_deg)
    for k, name in enumerate(names):
        if not rotational.get(name) or name not in ranges_rad:
            continue
        lo, hi = ranges_rad[name]
        v = values[:, k]
        if v.min() < lo - margin or v.max() > hi + margin:
            raise InputDataError(
                Path(path),
                f"column {name}: {np.degrees(v.min()):.1f} to {np.degrees(v.max()):.1f} deg, outside the model's "
                f"range {np.degrees(lo):.1f} to {np.degrees(hi):.1f} deg (+- {margin_deg:g} deg, config "
                "plausibility.coordinate_margin_deg); are the values in the unit the header's inDegrees says?")
