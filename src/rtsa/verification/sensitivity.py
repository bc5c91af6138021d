"""Sensitivity analysis of the geometry method (thesis 4.2.12, Tab. 3-7, Fig. 51-55).

On a seeded draw of shoulders (:func:`rtsa.verification.selection.choose_shoulders`), one setting of the
method is varied at a time, every other setting staying at the geometry stage's configured
value, and the total change d_T (``change_total_mm``) is reported per setting value and shoulder.

=============  ====================================  ========================================
analysis       grid value (config)                   setting of :class:`GeometrySettings`
=============  ====================================  ========================================
rotation       views to the full circle (18 .. 360)  ``rotation_increment_deg = 360 / value``
magnification  contour scale in % (80 .. 105)        ``fixed_magnification_pct = 100 (100/value - 1)``
ratio          mutual magnification in % (91 .. 115) ``fixed_clavicle_ratio = value / 100``
sphere_area    distance from the top of the head mm  ``head_band_mm = value``
nodes          mesh node count (60 000 .. 8 000)     ``mesh_nodes = value``
resection      articular tolerance in mm (0.5 .. 4)  ``articular_tolerance_mm = value``
=============  ====================================  ========================================

``resection`` (beyond the thesis, not in ``all`` by default) varies how deep the postoperative
model's resection reaches: the nodes within that distance of the articular sphere are the head
(geometry ``resection_rule: articular``; docs/geometry.md).

Tab. 4 prints the humerus magnification as 80-105 %, while the magnification of thesis 4.1 is
M = (image / true - 1) x 100 % (5.7-20.3 % in the cohort); the printed values are the scale that
takes the radiograph's contour to true size, 100 / (1 + M / 100) (the thesis's "actual" 87-93 %
are M = 7.5-15 %). The fixed value applies to both radiographs. Tab. 5's value is the mutual
magnification of the clavicle fit (thesis 4.2.8, default scan 90-110 %): the scale applied to the
postoperative contour to match the preoperative one.

A cell whose fit does not converge (the geometry stage's criterion: Nelder-Mead success and the
IoU threshold) is a result: d_T is NaN in the table, ``converged`` is false and ``flag`` says
which fit failed (the raw value is kept in ``change_total_raw_mm``); a setting with which the
method cannot run at all (e.g. a degenerate sphere fit) is NaN with the error in ``flag``.

Default marks (the thesis's green): rotation, sphere_area and nodes mark the grid value equal to
the configured default; magnification and ratio mark the grid value nearest the optimised value
of the default fit, and add an ``optimised`` row holding the default fit itself.

Speed: one job per drawn shoulder runs every analysis (:func:`shoulder_job`), so what the cells
have in common is done once: the radiographs are read once, the CT series and its marching-cubes
surface once (each node count of the nodes analysis decimates that surface, exactly as
``load_humerus`` would), the default fit of the shoulder is the geometry stage's result and is
reused for every cell whose settings equal it, and the geometry stage's fit cache does the rest
(:func:`rtsa.geometry.shared_scans`, :func:`rtsa.geometry.shared_fits`, no change to the method):
:func:`shared_cell_scans` caches the humerus scans and the clavicle fit by the exact bytes of
their inputs for the job - the clavicle fit is the same in every cell but the ratio analysis's,
the preoperative scan the same in every ratio cell - and :func:`shared_cell_fits` shares the
single contour fits among the cells of an analysis (the rotation grids' views are views of the
finest grid). The results are identical by construction
(tests/test_sensitivity_analyses.py, tests/test_sensitivity_shared_fits.py check it; rule
sensitivity_cache_check compares with a run without the caches). Searches warm-started from the
default fit were tried and not kept: they change printed digits of Tab. 6-7 (docs/verification.md).
"""

from __future__ import annotations

import contextlib
import logging
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np
import pandas as pd

log = logging.getLogger(__name__)

ANALYSES = ("rotation", "magnification", "ratio", "sphere_area", "nodes", "resection")
VALUE_LABEL = {
    "rotation": "Number of increments to full circle",
    "magnification": "Humerus magnification (contour scale) [%]",
    "ratio": "Preop-postop magnification ratio (clavicle) [%]",
    "sphere_area": "Sphere-fit area: vertical distance from the top of the head [mm]",
    "nodes": "Number of nodes of the humerus model",
    "resection": "Resection: articular tolerance of the postoperative model [mm]",
}
RESULT_COLUMNS = ["change_total_mm", "change_medial_mm", "change_inferior_mm", "cor_medial_mm", "cor_inferior_mm",
                  "prolongation_axial_mm", "prolongation_lateral_mm", "prolongation_total_mm"]
LONG_COLUMNS = ["analysis", "label", "shoulder_id", "patient_id", "row", "value", "setting", "setting_value",
                "is_default", "converged", "flag", *RESULT_COLUMNS, "change_total_raw_mm",
                "magnification_preop_pct", "magnification_postop_pct", "clavicle_ratio", "iou_preop", "iou_postop",
                "iou_clavicle", "n_views", "n_nodes", "sphere_radius_mm", "sphere_rms_mm", "reused", "seconds"]


def overrides(analysis: str, value: float) -> dict:
    """The GeometrySettings fields one grid value sets (see the module table)."""
    v = float(value)
    if analysis == "rotation":
        if v < 1 or abs(v - round(v)) > 1e-9:
            raise ValueError(f"rotation: the number of increments must be a positive integer, got {value}")
        return {"rotation_increment_deg": 360.0 / round(v)}
    if analysis == "magnification":
        if v <= 0:
            raise ValueError(f"magnification: contour scale must be > 0 %, got {value}")
        return {"fixed_magnification_pct": 100.0 * (100.0 / v - 1.0)}
    if analysis == "ratio":
        if v <= 0:
            raise ValueError(f"ratio: mutual magnification must be > 0 %, got {value}")
        return {"fixed_clavicle_ratio": v / 100.0}
    if analysis == "sphere_area":
        if v <= 0:
            raise ValueError(f"sphere_area: the band must be > 0 mm, got {value}")
        return {"head_band_mm": v}
    if analysis == "nodes":
        if v < 4 or abs(v - round(v)) > 1e-9:
            raise ValueError(f"nodes: the node count must be an integer >= 4, got {value}")
        return {"mesh_nodes": int(round(v))}
    if analysis == "resection":
        if v < 0:
            raise ValueError(f"resection: the articular tolerance must be >= 0 mm, got {value}")
        return {"articular_tolerance_mm": v}
    raise ValueError(f"unknown sensitivity analysis {analysis!r}; one of {', '.join(ANALYSES)}")


def settings_for(analysis: str, value: float, base):
    return replace(base, **overrides(analysis, value))


def setting_name(analysis: str) -> str:
    return next(iter(overrides(analysis, {"rotation": 72, "nodes": 1000}.get(analysis, 100))))


def optimised_value(analysis: str, default_result: dict) -> float | None:
    """The grid-unit value the default (optimised) fit chose, for magnification and ratio."""
    if analysis == "magnification":
        return 100.0 / (1.0 + default_result["preop_fit"]["magnification_pct"] / 100.0)
    if analysis == "ratio":
        return 100.0 * default_result["clavicle_fit"]["mutual_magnification"]
    return None


def default_value(analysis: str, base, default_result: dict | None = None) -> float | None:
    """The value the thesis marks as its own setting, in grid units."""
    if analysis == "rotation":
        return 360.0 / base.rotation_increment_deg
    if analysis == "sphere_area":
        return float(base.head_band_mm)
    if analysis == "resection":
        return float(base.articular_tolerance_mm)
    if analysis == "nodes":
        return None if base.mesh_nodes is None else float(base.mesh_nodes)
    if default_result is None:
        return None
    return optimised_value(analysis, default_result)


def marked_value(analysis: str, values, base, default_result: dict | None) -> float | None:
    """The grid value marked as the default (equal to it, or nearest the optimised value)."""
    d = default_value(analysis, base, default_result)
    vals = np.asarray(list(values), float)
    if d is None or not len(vals):
        return None
    if analysis in ("magnification", "ratio"):
        return float(vals[np.argmin(np.abs(vals - d))])
    hit = vals[np.isclose(vals, d)]
    return float(hit[0]) if len(hit) else None


# ------------------------------------------------------------------------------------------
# inputs and cells
# ------------------------------------------------------------------------------------------


@dataclass
class ShoulderInputs:
    """One shoulder's data, read once per job: both radiographs, and the mesh per node count.

    ``mesh_for(n)`` is the geometry stage's ``load_humerus(ct, threshold_hu, n)`` (cached by
    ``n``), so every cell runs on exactly the mesh that ``run_shoulder`` with its settings would
    use. A ready mesh (tests) can be given instead of a CT path.
    """

    shoulder_id: str
    patient_id: str
    side: str
    glenosphere: str
    preop: object
    postop: object
    ct: str | None = None
    threshold_hu: float | None = None  # with ``ct``: config geometry.bone_threshold_hu
    surface: str = "threshold"  # with ``ct``: config geometry.surface_level (rtsa.geometry.mesh)
    ct_series: str = ""  # with ``ct``: the sheet's ct_series (the series of a folder with several)
    mesh: object = None
    _meshes: dict | None = None
    _surface: tuple | None = None

    def mesh_for(self, n_nodes):
        if self.mesh is not None:
            return self.mesh
        if self._meshes is None:
            self._meshes = {}
        if n_nodes not in self._meshes:
            t0 = time.perf_counter()
            self._meshes[n_nodes] = self._reduce(n_nodes)
            log.info("%s: mesh with %s nodes made in %.1f s", self.shoulder_id, len(self._meshes[n_nodes].vertices),
                     time.perf_counter() - t0)
        return self._meshes[n_nodes]

    def _reduce(self, n_nodes):
        """``load_humerus(ct, threshold_hu, n_nodes)``, from the full surface read once (the CT
        series and its marching cubes are the same for every node count)."""
        from rtsa.geometry import decimate, reduced

        if self._surface is None:
            self._surface = _full_surface(self.ct, self.threshold_hu, self.ct_series, self.surface)
        path, surface = self._surface
        if path is None:  # an STL file is taken as it is, then decimated (load_humerus)
            return decimate(surface, n_nodes) if n_nodes is not None and len(surface.vertices) > n_nodes else surface
        return reduced(surface, n_nodes, path)


def _full_surface(ct, threshold_hu, series: str = "", surface: str = "threshold"):
    """(path for the mesh check or None for an STL file, the undecimated surface), as
    :func:`rtsa.geometry.pipeline.load_humerus` reads it."""
    from rtsa.geometry import ct_surface
    from rtsa.io import read_ct_series, read_stl

    if Path(ct).suffix.lower() == ".stl":
        return None, read_stl(ct)
    volume = read_ct_series(ct, series=series)
    return volume.path, ct_surface(volume, threshold_hu, surface=surface)


def load_inputs(row: dict, root, *, min_contour_points: int, threshold_hu: float,
                radiograph_kw: dict, surface: str = "threshold") -> ShoulderInputs:
    """The geometry stage's readers (:mod:`rtsa.geometry.pipeline`), as ``run_shoulder`` calls them."""
    from rtsa.geometry import ct_series_of, load_radiograph

    root = Path(root)
    kw = dict(radiograph_kw)
    pre = load_radiograph(root / row["preop_radiograph"], root / row["preop_segmentation"], postop=False,
                          min_contour_points=min_contour_points, **kw)
    post = load_radiograph(root / row["postop_radiograph"], root / row["postop_segmentation"], postop=True,
                           min_contour_points=min_contour_points, **kw)
    return ShoulderInputs(str(row["shoulder_id"]), str(row.get("patient_id", "")), row["side"], row["glenosphere"],
                          pre, post, ct=str(root / row["ct"]), threshold_hu=float(threshold_hu),
                          surface=surface, ct_series=ct_series_of(row))


def _settings_dict(settings) -> dict:
    return {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(settings).items()}


def same_settings(settings, result: dict | None) -> bool:
    return result is not None and _settings_dict(settings) == result.get("settings")


def run_cell(inputs: ShoulderInputs, settings) -> tuple[dict | None, str]:
    """``measure_shoulder`` with these settings; (result, "") or (None, error) when the method
    cannot run with them (a result of the analysis, not a crash)."""
    from scipy.spatial import QhullError

    from rtsa.geometry import measure_shoulder

    try:
        res = measure_shoulder(inputs.mesh_for(settings.mesh_nodes), inputs.preop, None if settings.virtual_surgery else inputs.postop,
                               side=inputs.side, glenosphere=inputs.glenosphere, settings=settings)
    except (ValueError, np.linalg.LinAlgError, QhullError) as exc:  # InputDataError is a ValueError
        log.warning("%s: the method failed with %s: %s", inputs.shoulder_id, _settings_dict(settings), exc)
        return None, f"failed: {exc}"
    res["shoulder_id"] = inputs.shoulder_id
    res["patient_id"] = inputs.patient_id
    return res, ""


def cell_record(analysis: str, value: float, row: str, result: dict | None, error: str, *, label: str = "",
                shoulder_id: str = "", patient_id: str = "", is_default: bool = False, reused: bool = False,
                seconds: float = float("nan")) -> dict:
    ov = overrides(analysis, value) if row == "grid" else {}
    name = setting_name(analysis)
    rec = {"analysis": analysis, "label": label, "shoulder_id": shoulder_id, "patient_id": patient_id, "row": row,
           "value": float(value), "setting": name, "setting_value": ov.get(name, np.nan), "is_default": bool(is_default),
           "reused": bool(reused), "seconds": float(seconds)}
    if result is None:
        rec.update({"converged": False, "flag": error, **{c: np.nan for c in RESULT_COLUMNS},
                    "change_total_raw_mm": np.nan})
        return {c: rec.get(c, np.nan) for c in LONG_COLUMNS}
    r = result["results"]
    ok = bool(result["converged"])
    rec.update({
        "converged": ok,
        "flag": "" if ok else "not converged: " + ", ".join(result.get("not_converged", [])),
        **{c: (float(r[c]) if ok else np.nan) for c in RESULT_COLUMNS},
        "change_total_raw_mm": float(r["change_total_mm"]),
        "magnification_preop_pct": float(result["preop_fit"]["magnification_pct"]),
        "magnification_postop_pct": float(result["postop_fit"]["magnification_pct"]),
        "clavicle_ratio": float(result["clavicle_fit"]["mutual_magnification"]),
        "iou_preop": float(result["preop_fit"]["iou"]), "iou_postop": float(result["postop_fit"]["iou"]),
        "iou_clavicle": float(result["clavicle_fit"]["iou"]),
        "n_views": int(result["n_views"]), "n_nodes": int(result["mesh"]["n_nodes"]),
        "sphere_radius_mm": float(result["sphere"]["radius_mm"]),
        "sphere_rms_mm": float(result["sphere"]["rms_residual_mm"]),
    })
    if row == "optimised":
        rec["setting_value"] = float(value)
    return {c: rec.get(c, np.nan) for c in LONG_COLUMNS}


# ------------------------------------------------------------------------------------------
# caching within a job: the geometry stage's fit cache at its two levels
# ------------------------------------------------------------------------------------------


@contextlib.contextmanager
def shared_cell_scans(on: bool = True, stats: dict | None = None):
    """With ``on``, one :func:`rtsa.geometry.shared_scans` block around the cells (a shoulder's job,
    or one analysis run alone): a humerus scan or clavicle fit whose inputs are byte-identical to an
    earlier one's is made once - the clavicle fit is the same in every cell but the ratio
    analysis's, the preoperative scan the same in every ratio cell. ``stats`` counts the ``hits``
    and ``misses``; an inner block (the analysis inside its job) shares the outer one's."""
    if not on:
        yield None
        return
    from rtsa.geometry import shared_scans

    with shared_scans(stats) as counts:
        yield counts


@contextlib.contextmanager
def shared_cell_fits(on: bool = True):
    """With ``on``, one :func:`rtsa.geometry.shared_fits` block around the cells of an analysis:
    a contour fit (``Moving.fit``) of the same outline onto the same model view at the same scale
    from the same starts with the same options is run once for all cells instead of once per
    cell. The fit is deterministic and keyed by the exact bytes of its inputs, so every cell is
    what it is without the block. The rotation analysis gains most: the views of 18, 24, 30, 36,
    45, 72, 120 and 180 increments are views of the 360-increment grid (the angles are whole
    degrees, computed exactly, and each view's hull is projected on its own), and a view's coarse
    fits and magnification scan do not depend on the other views of the grid. The cells of the
    other analyses change the scale (magnification, ratio) or the model (sphere_area, nodes) and
    share little."""
    if not on:
        yield None
        return
    from rtsa.geometry import shared_fits

    with shared_fits() as cache:
        yield cache


# ------------------------------------------------------------------------------------------
# one analysis on one shoulder, and the tables
# ------------------------------------------------------------------------------------------


def run_default(inputs: ShoulderInputs, base) -> dict:
    """The default fit of a shoulder (every setting as configured); raises if it cannot run."""
    res, err = run_cell(inputs, base)
    if res is None:
        raise RuntimeError(f"{inputs.shoulder_id}: the default fit failed ({err})")
    return res


def run_analysis(inputs: ShoulderInputs, analysis: str, values, base, *, default_result: dict | None = None,
                 label: str = "", cache: bool) -> pd.DataFrame:
    """Every grid value of one analysis on one shoulder -> long table rows (see module doc)."""
    values = [float(v) for v in values]
    for v in values:
        overrides(analysis, v)  # validates the whole grid before any fit
    marked = marked_value(analysis, values, base, default_result)
    recs = []
    # the contour-fit cache lives for one analysis (its cells share fits), the scan cache for the job
    with shared_cell_fits(cache), shared_cell_scans(cache) as counts:
        for v in values:
            s = settings_for(analysis, v, base)
            t0 = time.perf_counter()
            if same_settings(s, default_result):
                res, err, reused = default_result, "", True
            else:
                res, err = run_cell(inputs, s)
                reused = False
            dt = time.perf_counter() - t0
            rec = cell_record(analysis, v, "grid", res, err, label=label, shoulder_id=inputs.shoulder_id,
                              patient_id=inputs.patient_id, is_default=marked is not None and np.isclose(v, marked),
                              reused=reused, seconds=dt)
            log.info("%s %s %s = %g: d_T = %s mm (%s) %.1f s%s", inputs.shoulder_id, label, analysis, v,
                     f"{rec['change_total_raw_mm']:.3f}", "converged" if rec["converged"] else rec["flag"], dt,
                     " (default fit reused)" if reused else "")
            recs.append(rec)
    if default_result is not None and analysis in ("magnification", "ratio"):
        recs.append(cell_record(analysis, optimised_value(analysis, default_result), "optimised", default_result, "",
                                label=label, shoulder_id=inputs.shoulder_id, patient_id=inputs.patient_id,
                                is_default=False, reused=True, seconds=0.0))
    if cache:
        log.info("%s %s: fits cached %d, computed %d (so far in this job)", inputs.shoulder_id, analysis,
                 counts["hits"], counts["misses"])
    return pd.DataFrame(recs, columns=LONG_COLUMNS)


def aggregate(frames: list[pd.DataFrame], selection: pd.DataFrame, analysis: str, values) -> pd.DataFrame:
    """The long table of one analysis over the drawn shoulders, in draw order then grid order."""
    df = pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=LONG_COLUMNS)
    bad = set(df["analysis"]) - {analysis}
    if bad:
        raise ValueError(f"aggregate({analysis}): rows of other analyses {sorted(bad)}")
    missing = set(selection["shoulder_id"]) - set(df["shoulder_id"])
    if missing:
        raise ValueError(f"aggregate({analysis}): no cells for shoulder(s) {sorted(missing)}")
    order = {sid: i for i, sid in enumerate(selection["shoulder_id"])}
    labels = dict(zip(selection["shoulder_id"], selection["label"]))
    df = df[df["shoulder_id"].isin(order)].copy()
    df["label"] = df["shoulder_id"].map(labels)
    grid = {float(v): i for i, v in enumerate(values)}
    df["_s"] = df["shoulder_id"].map(order)
    df["_v"] = [grid.get(float(v), len(grid)) if r == "grid" else len(grid) + 1 for v, r in zip(df["value"], df["row"])]
    return df.sort_values(["_s", "_v"], kind="stable").drop(columns=["_s", "_v"]).reset_index(drop=True)[LONG_COLUMNS]


def value_text(analysis: str, value: float) -> str:
    if analysis == "rotation":
        n = int(round(value))
        inc = 360.0 / n
        return f"{n} ({inc:g} deg)"
    if analysis in ("magnification", "ratio"):
        return f"{value:.4g} %"
    if analysis in ("sphere_area", "resection"):
        return f"{value:g} mm"
    return f"{int(round(value))}"


def display_table(long: pd.DataFrame, analysis: str) -> pd.DataFrame:
    """The printed layout of Tab. 3-7: one row per setting value, one column per patient, d_T to
    two decimals, "-" where the fit did not converge, "*" after the marked default."""
    labels = list(dict.fromkeys(long["label"]))
    rows = []
    keys = list(dict.fromkeys(zip(long["row"], long["value"].round(9)))) if len(long) else []
    grid_keys = [k for k in keys if k[0] == "grid"]
    for kind, v in grid_keys + ([("optimised", None)] if (long["row"] == "optimised").any() else []):
        out = {"row": kind, "value": v if kind == "grid" else np.nan,
               "setting": value_text(analysis, v) if kind == "grid" else "optimised (default fit)"}
        for lab in labels:
            sel = long[(long["label"] == lab) & (long["row"] == kind)]
            if kind == "grid":
                sel = sel[np.isclose(sel["value"], v)]
            if sel.empty:
                out[f"Patient {lab}"] = "x"
                continue
            r = sel.iloc[0]
            txt = f"{r['change_total_mm']:.2f}" if r["converged"] else "-"
            if kind == "optimised":
                txt += f" at {value_text(analysis, r['value'])}"
            out[f"Patient {lab}"] = txt + ("*" if r["is_default"] else "")
        rows.append(out)
    return pd.DataFrame(rows)


# ------------------------------------------------------------------------------------------
# jobs (called by workflow/scripts/sensitivity_*.py)
# ------------------------------------------------------------------------------------------


def _inputs_for(sheet_path, shoulder_id: str, run):
    from rtsa.geometry import radiograph_kwargs
    from rtsa.verification.selection import sheet_row

    base = run.settings()
    row = sheet_row(sheet_path, shoulder_id)
    inputs = load_inputs(row, run.root, min_contour_points=base.min_contour_points, threshold_hu=run.threshold_hu,
                         surface=base.surface_level,
                         radiograph_kw=radiograph_kwargs(row, run.radiograph_kw, base))
    return inputs, base


def analysis_job(sheet_path, selection_path, default_path, shoulder_id: str, analysis: str, values, run, *,
                 cache: bool) -> pd.DataFrame:
    """One analysis on one drawn shoulder -> its long-table rows. ``default_path`` is the geometry
    stage's result of the shoulder (results/geometry/<shoulder>/geometry.json), reused as the
    default fit when it was made with the same settings (else the default is recomputed)."""
    inputs, base, default, label = _job_setup(sheet_path, selection_path, default_path, shoulder_id, run)
    return run_analysis(inputs, analysis, values, base, default_result=default, label=label, cache=cache)


def shoulder_job(sheet_path, selection_path, default_path, shoulder_id: str, grids: dict, run, *,
                 cache: bool) -> dict[str, pd.DataFrame]:
    """Every analysis of ``grids`` (analysis -> values) on one drawn shoulder -> analysis -> its
    long-table rows, as :func:`analysis_job` per analysis gives them. The work the analyses have in
    common is done once: the radiographs, the CT series and its surface (decimated per node count),
    the default fit, and (``cache``) every humerus scan, clavicle fit and contour fit with the same
    inputs (:func:`shared_cell_scans` for the job, :func:`shared_cell_fits` per analysis: the
    analyses share no contour fits that a shared scan does not already cover)."""
    unknown = [a for a in grids if a not in ANALYSES]
    if unknown:
        raise ValueError(f"unknown sensitivity analysis {unknown}; one of {', '.join(ANALYSES)}")
    inputs, base, default, label = _job_setup(sheet_path, selection_path, default_path, shoulder_id, run)
    out = {}
    with shared_cell_scans(cache):
        for analysis in (a for a in ANALYSES if a in grids):
            out[analysis] = run_analysis(inputs, analysis, grids[analysis], base, default_result=default, label=label,
                                         cache=cache)
    return out


def _job_setup(sheet_path, selection_path, default_path, shoulder_id: str, run):
    from rtsa.io import read_json
    from rtsa.verification.selection import selection_label

    inputs, base = _inputs_for(sheet_path, shoulder_id, run)
    default = read_json(default_path) if default_path else None
    if not same_settings(base, default):
        log.warning("%s: %s was made with other settings; the default fit is recomputed", shoulder_id, default_path)
        default = run_default(inputs, base)
    return inputs, base, default, selection_label(selection_path, shoulder_id)


def table_job(cell_paths, selection_path, analysis: str, values) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The long table and the printed layout of one analysis from its per-shoulder cells."""
    from rtsa.verification import targets

    frames = [targets.SENS_CELLS.read(p) for p in cell_paths]
    frames = [f.assign(flag=f["flag"].fillna("")) for f in frames]
    selection = targets.SENS_SELECTION.read(selection_path)
    long = aggregate(frames, selection, analysis, values)
    return long, display_table(long, analysis)


def cache_check(sheet_path, selection_path, default_path, cells_path, shoulder_id: str, analysis: str, values,
                run) -> dict:
    """Re-run one analysis job without the scan cache and compare with its cached cells file, at the
    file's precision (both written with ``write_tsv``): the speed-up must not change the table."""
    import tempfile

    from rtsa.verification import targets

    cached = targets.SENS_CELLS.read(cells_path)
    t0 = time.perf_counter()
    plain = analysis_job(sheet_path, selection_path, default_path, shoulder_id, analysis, values, run, cache=False)
    seconds = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as tmp:
        plain = targets.SENS_CELLS.read(targets.SENS_CELLS.write(plain, Path(tmp) / "plain.tsv"))
    cols = [c for c in LONG_COLUMNS if c not in ("seconds", "label")]
    a, b = plain[cols].reset_index(drop=True), cached[cols].reset_index(drop=True)
    same = a.shape == b.shape and bool(a.fillna("NA").astype(str).eq(b.fillna("NA").astype(str)).all().all())
    diff = (a["change_total_raw_mm"] - b["change_total_raw_mm"]).abs().max() if a.shape == b.shape else np.nan
    return {"analysis": analysis, "shoulder_id": shoulder_id, "rows": int(len(a)), "identical": same,
            "max_abs_diff_d_T_mm": float(diff), "seconds_uncached": seconds,
            "seconds_cached": float(cached["seconds"].sum())}


__all__ = ["cache_check", "analysis_job", "shoulder_job", "table_job", "ANALYSES", "VALUE_LABEL", "LONG_COLUMNS", "RESULT_COLUMNS",
           "overrides", "settings_for", "default_value", "marked_value", "optimised_value", "ShoulderInputs",
           "load_inputs", "run_cell", "run_default", "run_analysis", "shared_cell_scans", "aggregate",
           "display_table", "value_text", "cell_record", "same_settings", "shared_cell_fits"]
