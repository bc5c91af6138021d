"""Verification of the geometry method by virtual surgery (thesis 4.2.11, Tab. 2).

For a seeded draw of included shoulders, the "postoperative" radiograph is made from the
preoperative one by removing the humeral head in silico (no implant, no displacement of the
humerus: the geometry stage's ``GeometrySettings(virtual_surgery=True)``, see
:func:`rtsa.geometry.shoulder.virtual_postop`), and the unchanged method is run.

The cut (config ``verification.virtual_cut``): ``model_margin`` (default) cuts the contour at a
line through the articular margin of the very model the postoperative fit uses, projected with
the fitted preoperative pose (:func:`margin_cut`): the contour then lacks what the resected
model lacks. ``neck_line`` is the fixed osteotomy line of the thesis's description
(``neck_resection_depth`` head radii below the head centre, normal to a neck axis at
``neck_shaft_angle_deg``), which on a real humerus also removes bone between the articular margin
and that line that the resected model keeps (docs/verification.md). The COR does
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
from pathlib import Path

import numpy as np
import pandas as pd
import shapely

from rtsa.errors import InputDataError
from rtsa.geometry import GeometryRun
from rtsa.verification.selection import selection_label, sheet_row

log = logging.getLogger(__name__)

# Tab. 2 columns: (output column, column of the geometry result)
TAB2 = {"inferior_shift_mm": "change_inferior_mm", "medial_shift_mm": "change_medial_mm",
        "d_T_mm": "change_total_mm"}


#: config verification keys of the virtual cut -> GeometrySettings fields
CUT_KEYS = {"virtual_cut": "virtual_cut", "neck_resection_depth": "virtual_resection_depth",
            "neck_shaft_angle_deg": "virtual_neck_shaft_angle_deg"}
#: config verification key of model_margin: the outline distance that tells the cut from the full outline
MARGIN_KEY = "margin_outline_tolerance_mm"


def cut_config(verification: dict) -> dict:
    """The virtual cut's keys of config ``verification`` (what a shoulder job depends on)."""
    return {k: verification[k] for k in (*CUT_KEYS, MARGIN_KEY)}


def virtual_settings(settings, cut: dict):
    """The unchanged method with the virtual surgery switched on and the cut of config
    ``verification`` (:func:`cut_config`)."""
    if cut["virtual_cut"] not in ("model_margin", "neck_line"):
        raise ValueError(f"verification.virtual_cut must be 'model_margin' or 'neck_line', got {cut['virtual_cut']!r}")
    return replace(settings, virtual_surgery=True, virtual_cut_line=None,
                   **{field: (float(cut[k]) if k != "virtual_cut" else cut[k]) for k, field in CUT_KEYS.items()})


def _runs(values: np.ndarray) -> list[np.ndarray]:
    """Index runs of True in a cyclic boolean array (a run across the end wraps round)."""
    idx = np.flatnonzero(values)
    if len(idx) == 0:
        return []
    if len(idx) == len(values):
        return [idx]
    start = int(np.flatnonzero(~values)[0]) + 1  # begin just after a False: no run is split
    order = np.roll(np.arange(len(values)), -start)
    runs, cur = [], []
    for i in order:
        if values[i]:
            cur.append(i)
        elif cur:
            runs.append(np.array(cur))
            cur = []
    if cur:
        runs.append(np.array(cur))
    return runs


def margin_line(full_hull: np.ndarray, resected_hull: np.ndarray, radius: float, tol_mm: float,
                step_mm: float = 0.25):
    """The line through the projected articular margin in one view (model view frame: the head
    centre at the origin, ``radius`` the head sphere's): the part of the resected model's outline
    (convex hull) that lies more than ``tol_mm`` inside the full model's outline and within the
    head's circle - where the resection bridges over the removed articular surface, whose margin
    lies on the sphere - sampled every ``step_mm``; its longest run, with its two ends, fitted by
    a total-least-squares line. Returns (point, unit direction) [mm]."""
    full = shapely.Polygon(full_hull).exterior
    ring = shapely.LinearRing(resected_hull).segmentize(step_mm)
    pts = np.asarray(ring.coords)[:-1]
    inside = (shapely.distance(shapely.points(pts), full) > tol_mm) & (np.linalg.norm(pts, axis=1) < radius)
    runs = _runs(inside)
    if not runs:
        raise ValueError(f"the resected model's outline nowhere lies {tol_mm:g} mm inside the full model's within the "
                         "head's circle in the fitted view: no articular margin to cut at "
                         "(verification.margin_outline_tolerance_mm)")
    run = max(runs, key=len)
    n = len(pts)
    ends = [(int(run[0]) - 1) % n, (int(run[-1]) + 1) % n]  # the samples where the cut meets the outline
    sel = pts[np.concatenate([[ends[0]], run, [ends[1]]])]
    centre = sel.mean(axis=0)
    _, _, vt = np.linalg.svd(sel - centre)
    return centre, vt[0] / np.linalg.norm(vt[0])


def margin_cut(mesh, pre, settings, tol_mm: float, model=None):
    """``settings`` with ``virtual_cut_line`` for ``virtual_cut: model_margin``: the geometry
    stage's model of ``mesh`` (:func:`rtsa.geometry.humerus_model`, or ``model`` when already
    built) and preoperative fit of ``pre`` (:func:`rtsa.geometry.fit_preop` over
    :func:`rtsa.geometry.scanned_magnifications`: the fit :func:`rtsa.geometry.measure_shoulder`
    makes, so the fit is the one it repeats), the model's resection (``geometry.resection_rule``,
    as the postoperative fit's model), and :func:`margin_line` between the full and the resected
    model's outlines in the fitted view. Returns (settings, the preoperative fit, the model: pass
    it to measure_shoulder)."""
    from rtsa.geometry import fit_preop, humerus_model, project, resection, scanned_magnifications

    s = settings
    if model is None:
        model = humerus_model(mesh, s)
    pre_fit = fit_preop(pre, model, scanned_magnifications(s), s)
    res = resection(model.verts, model.axis, s, normals=model.normals, edges=model.mesh.edges_unique)
    kept = project(model.verts[res.keep], model.axis, pre_fit.angle_deg)
    hull = np.asarray(shapely.MultiPoint(kept).convex_hull.exterior.coords)[:-1]
    point, direction = margin_line(model.hulls[pre_fit.view_index], hull, model.axis.sphere.radius, tol_mm)
    line = tuple(float(v) for v in (*point, *direction))
    return replace(s, virtual_cut_line=line), pre_fit, model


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


def _virtual_run(row: dict, root, settings, cut: dict, *, threshold_hu: float, radiograph_kw: dict):
    """``run_shoulder`` with the virtual surgery; with ``model_margin`` the cut is found first
    (:func:`margin_cut`, on the mesh and radiograph ``run_shoulder`` reads), its humerus model is
    the one the measurement fits (not built again) and the repeated preoperative scan is taken
    from the geometry stage's scan cache (:func:`rtsa.geometry.shared_scans`)."""
    from rtsa.geometry import ct_series_of, load_humerus, load_radiograph, radiograph_kwargs, run_shoulder, shared_scans

    s = virtual_settings(settings, cut)
    run_kw = {"threshold_hu": threshold_hu, "radiograph_kw": radiograph_kw}
    if s.virtual_cut != "model_margin":
        return run_shoulder(row, root, s, **run_kw)[0]
    root = Path(root)
    with shared_scans():
        mesh = load_humerus(root / row["ct"], threshold_hu=threshold_hu, n_nodes=s.mesh_nodes,
                            stl_orientation=s.stl_orientation, ct_series=ct_series_of(row), surface=s.surface_level)
        pre = load_radiograph(root / row["preop_radiograph"], root / row["preop_segmentation"], postop=False,
                              min_contour_points=s.min_contour_points, **radiograph_kwargs(row, radiograph_kw, s))
        s, pre_fit, model = margin_cut(mesh, pre, s, float(cut[MARGIN_KEY]))
        res = run_shoulder(row, root, s, model=model, **run_kw)[0]
    if res["preop_fit"]["view_index"] != pre_fit.view_index or res["preop_fit"]["pose"] != pre_fit.fit.pose.as_dict():
        raise ValueError("the preoperative fit of the virtual surgery differs from the one its cut was found with")
    return res


def run_virtual_surgery(row: dict, root, settings, label: str, *, cut: dict, **run_kw) -> dict:
    """Virtual surgery on one shoulder of the sheet: the geometry stage's ``run_shoulder`` with
    ``virtual_surgery=True`` and the cut of config verification (``cut``: :func:`cut_config`);
    returns the Tab. 2 record and the full result."""
    try:
        res = _virtual_run(row, root, settings, cut, **run_kw)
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


def shoulder_job(sheet_path, selection_path, shoulder_id: str, run: GeometryRun, cut: dict) -> dict:
    """Virtual surgery on one drawn shoulder (``cut``: :func:`cut_config` of config verification)
    -> {"record": Tab. 2 row, "result": full result}."""
    row = sheet_row(sheet_path, shoulder_id)
    label = selection_label(selection_path, shoulder_id)
    return run_virtual_surgery(row, run.root, run.settings(), label, cut=cut, **run.run_kw())

