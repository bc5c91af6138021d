"""Which shoulders stage 3 works on. It runs the geometry stage's method on them as that stage
does: a :class:`~rtsa.geometry.GeometryRun` of the config, which the stage's jobs rebuild from
their rules' parameters with :func:`~rtsa.geometry.geometry_run` (both re-exported here for them).

The draw (:func:`choose_shoulders`, used by the virtual surgeries and the sensitivity analyses):
the included shoulders of the geometry sheet, sorted by id, ``numpy.random.default_rng(seed)``
choosing ``n`` without replacement; patients are labelled A, B, C ... in draw order.
"""

from __future__ import annotations

import csv
import string

import numpy as np
import pandas as pd

from rtsa.errors import InputDataError
from rtsa.geometry import GeometryRun as GeometryRun, geometry_run as geometry_run  # re-exported (module doc)
from rtsa.geometry import targets as geometry_targets

SELECTION_COLUMNS = ["label", "shoulder_id", "patient_id", "side", "glenosphere", "draw_seed", "draw_index"]


def patient_labels(n: int) -> list[str]:
    """A, B, ..., Z, AA, AB, ... (the thesis names the drawn patients by letters)."""
    out = []
    for i in range(n):
        s, k = "", i
        while True:
            s = string.ascii_uppercase[k % 26] + s
            k = k // 26 - 1
            if k < 0:
                break
        out.append(s)
    return out


def choose_shoulders(sheet: pd.DataFrame, n: int, seed: int, *, path=None, key: str = "") -> pd.DataFrame:
    """Seeded draw of ``n`` included shoulders of the geometry sheet (see module doc).

    ``sheet`` is :func:`rtsa.geometry.pipeline.read_shoulder_sheet`'s frame (column ``excluded``);
    a sheet without that column counts every row as included. ``key``: the config key of ``n``,
    named by the error of too small a sheet.
    """
    if n < 1:
        raise ValueError(f"number of shoulders to draw must be >= 1, got {n}")
    inc = sheet[~sheet["excluded"].astype(bool)] if "excluded" in sheet else sheet
    inc = inc.sort_values("shoulder_id", kind="stable").reset_index(drop=True)
    if len(inc) < n:
        where = f" (config {key} = {n}: at most {len(inc)} with this sheet)" if key else ""
        raise InputDataError(path, f"{len(inc)} included shoulder(s) in the sheet, {n} needed for the draw{where}")
    idx = np.random.default_rng(int(seed)).choice(len(inc), size=int(n), replace=False)
    chosen = inc.iloc[idx].reset_index(drop=True)
    out = pd.DataFrame({
        "label": patient_labels(n),
        "shoulder_id": chosen["shoulder_id"].astype(str),
        "patient_id": chosen["patient_id"].astype(str) if "patient_id" in chosen else "",
        "side": chosen["side"] if "side" in chosen else "",
        "glenosphere": chosen["glenosphere"] if "glenosphere" in chosen else "",
        "draw_seed": int(seed),
        "draw_index": [int(i) for i in idx],
    })
    return out[SELECTION_COLUMNS]


def read_sheet(path):
    from rtsa.geometry import read_shoulder_sheet

    return read_shoulder_sheet(path)


def select_job(sheet_path, n: int, seed: int, key: str = "") -> pd.DataFrame:
    return choose_shoulders(read_sheet(sheet_path), int(n), int(seed), path=sheet_path, key=key)


def sheet_row(sheet_path, shoulder_id: str) -> dict:
    sheet = read_sheet(sheet_path)
    sel = sheet[sheet["shoulder_id"] == shoulder_id]
    if sel.empty:
        raise InputDataError(sheet_path, f"no shoulder {shoulder_id!r} in the sheet")
    return sel.iloc[0].to_dict()


def selection_label(selection_path, shoulder_id: str) -> str:
    from rtsa.verification import targets

    sel = targets.VER_SELECTION.read(selection_path)
    hit = sel[sel["shoulder_id"] == shoulder_id]
    if hit.empty:
        raise InputDataError(selection_path, f"shoulder {shoulder_id!r} is not in the draw")
    return str(hit.iloc[0]["label"])


def drawn_ids(selection_path) -> list[str]:
    """Shoulder ids of a draw (results/.../selection.tsv), in draw order (used by the rules)."""
    with open(selection_path, newline="") as fh:
        return [r["shoulder_id"] for r in csv.DictReader(fh, delimiter="\t")]




def sheet_files(sheet_path, shoulder_id: str) -> list[str]:
    """The raw files of one shoulder from a checked sheet (so that a changed file re-runs its jobs)."""
    row = geometry_targets.sheet_rows(sheet_path).get(shoulder_id)
    return [row[c] for c in geometry_targets.FILE_COLUMNS] if row else []

