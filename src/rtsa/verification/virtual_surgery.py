"""Verification of the geometry method by virtual surgery (thesis 4.2.11, Tab. 2).

For a seeded draw of included shoulders, the "postoperative" radiograph is made from the
preoperative one by removing the humeral head in silico (no implant, no displacement of the
humerus: the geometry stage's ``GeometrySettings(virtual_surgery=True)``, see
:func:`rtsa.geometry.shoulder.virtual_postop`), and the unchanged method is run. The COR does
not move in a virtual surgery, so the total change d_T equals the apparent displacement of the
humerus; its expected value is zero. Tab. 2 lists per patient the inferior shift, the medial
shift and |d_T|, then the mean and SD (ddof = 1) of each column over the patients; the mean
|d_T| is the mean of the per-patient lengths (as the thesis computes it), not the length of
the mean vector.

Which shoulders are drawn is :func:`choose_shoulders` (also used by the sensitivity analysis):
the included shoulders of the geometry sheet, sorted by id, ``numpy.random.default_rng(seed)``
choosing ``n`` without replacement; patients are labelled A, B, C ... in draw order.
"""

from __future__ import annotations

import logging
from dataclasses import replace

import numpy as np
import pandas as pd

from rtsa.errors import InputDataError
from rtsa.verification.selection import GeometryRun, selection_label, sheet_row

log = logging.getLogger(__name__)

# Tab. 2 columns: (output column, column of the geometry result)
TAB2 = {"inferior_shift_mm": "change_inferior_mm", "medial_shift_mm": "change_medial_mm",
        "d_T_mm": "change_total_mm"}


def virtual_settings(settings):
    """The unchanged method with the virtual surgery switched on."""
    return replace(settings, virtual_surgery=True)


def virtual_surgery_record(result: dict, label: str) -> dict:
    """One Tab. 2 row from a geometry result dict (``measure_shoulder`` / ``run_shoulder``)."""
    r = result["results"]
    rec = {"label": label, "shoulder_id": result.get("shoulder_id", ""), "patient_id": result.get("patient_id", "")}
    rec.update({k: float(r[v]) for k, v in TAB2.items()})
    rec.update({
        "prolongation_axial_mm": float(r["prolongation_axial_mm"]),
        "prolongation_lateral_mm": float(r["prolongation_lateral_mm"]),
        "converged": bool(result["converged"]),
        "flag": "" if result["converged"] else "not converged: " + ", ".join(result.get("not_converged", [])),
        "magnification_preop_pct": float(result["preop_fit"]["magnification_pct"]),
        "magnification_postop_pct": float(result["postop_fit"]["magnification_pct"]),
        "iou_preop": float(result["preop_fit"]["iou"]),
        "iou_postop": float(result["postop_fit"]["iou"]),
        "iou_clavicle": float(result["clavicle_fit"]["iou"]),
        "view_preop_deg": float(result["preop_fit"]["view_angle_deg"]),
        "view_postop_deg": float(result["postop_fit"]["view_angle_deg"]),
    })
    return rec


def run_virtual_surgery(row: dict, root, settings, label: str, **run_kw) -> dict:
    """Virtual surgery on one shoulder of the sheet: the geometry stage's ``run_shoulder`` with
    ``virtual_surgery=True``; returns the Tab. 2 record and the full result."""
    from rtsa.geometry.pipeline import run_shoulder

    try:
        res, mesh = run_shoulder(row, root, virtual_settings(settings), **run_kw)
    except InputDataError:
        raise  # a bad file is the user's to fix, named in the message
    except (ValueError, np.linalg.LinAlgError) as exc:  # the method cannot run on this shoulder: a result
        log.warning("virtual surgery %s (%s) failed: %s", label, row.get("shoulder_id"), exc)
        rec = {"label": label, "shoulder_id": str(row.get("shoulder_id", "")),
               "patient_id": str(row.get("patient_id", "")), **{k: np.nan for k in TAB2},
               "converged": False, "flag": f"failed: {exc}"}
        return {"record": rec, "result": None}
    rec = virtual_surgery_record(res, label)
    log.info("virtual surgery %s (%s): inferior %.3f mm, medial %.3f mm, d_T %.3f mm, converged %s",
             label, rec["shoulder_id"], rec["inferior_shift_mm"], rec["medial_shift_mm"], rec["d_T_mm"],
             rec["converged"])
    return {"record": rec, "result": res}


def virtual_surgery_table(records: list[dict]) -> pd.DataFrame:
    """Tab. 2: per patient rows (in label order) then ``MEAN`` and ``SD`` rows.

    A shoulder whose fit did not converge keeps its row (flagged, values NaN) and is left out of
    the mean and SD; ``n`` of the summary rows says how many entered.
    """
    cols = list(TAB2)
    df = pd.DataFrame(records)
    if df.empty:
        raise ValueError("no virtual-surgery records")
    for c in ("shoulder_id", "patient_id", "flag"):
        if c not in df:
            df[c] = ""
    df = (df.assign(_len=df["label"].str.len()).sort_values(["_len", "label"], kind="stable")
          .drop(columns="_len").reset_index(drop=True))
    for c in cols:
        df[f"{c}_raw"] = df[c]
        df.loc[~df["converged"].astype(bool), c] = np.nan
    df["row"] = "patient"
    ok = df[df["converged"].astype(bool)]
    summary = []
    for name, fn in (("MEAN", lambda x: x.mean()), ("SD", lambda x: x.std(ddof=1))):
        summary.append({"row": name.lower(), "label": name, "n": int(len(ok)),
                        **{c: float(fn(ok[c])) if len(ok) else np.nan for c in cols}})
    df["n"] = 1
    out = pd.concat([df, pd.DataFrame(summary)], ignore_index=True)
    out["expected_d_T_mm"] = 0.0
    first = ["row", "label", "shoulder_id", "patient_id"] + cols + ["n", "converged", "flag"]
    return out[first + [c for c in out.columns if c not in first]]


def tab2_sentence(table: pd.DataFrame) -> str:
    """The thesis's sentence on Tab. 2 with the measured mean."""
    mean = table.loc[table["row"] == "mean"].iloc[0]
    sd = table.loc[table["row"] == "sd"].iloc[0]
    return (f"The overall mean humeral lengthening after the virtual surgeries is {mean['d_T_mm']:.2f} mm "
            f"(SD {sd['d_T_mm']:.2f} mm, n = {int(mean['n'])}); the expected value is 0 mm.")


def shoulder_job(sheet_path, selection_path, shoulder_id: str, run: GeometryRun) -> dict:
    """Virtual surgery on one drawn shoulder -> {"record": Tab. 2 row, "result": full result}."""
    row = sheet_row(sheet_path, shoulder_id)
    label = selection_label(selection_path, shoulder_id)
    return run_virtual_surgery(row, run.root, run.settings(), label, **run.run_kw())

