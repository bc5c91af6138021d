"""Files -> method -> files, for one shoulder and for the cohort.

* :func:`load_humerus` - CT series folder (or an STL given instead) -> decimated mesh;
* :func:`load_radiograph` - DICOM (pixel spacing) + segmentation CSV -> image-mm input;
* :func:`run_shoulder` - one shoulder's sheet row -> (result dict, mesh);
* :func:`cohort_tables` - the per-shoulder results + sheet -> cohort.tsv, exclusions.tsv;
* :func:`validation_table` - measured minus true (demo only; the caller passes the truth).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from rtsa.errors import InputDataError
from rtsa.geometry.columns import COHORT_COLUMNS, COVARIATES, INDICATIONS, OUTPUT_COLUMNS, SHEET_COLUMNS
from rtsa.geometry.targets import FILE_COLUMNS
from rtsa.io import numeric_columns, read_table
from rtsa.plausibility import covariate_problem

# The method's modules (trimesh, scikit-image, pydicom, shapely, scipy: about 1 s of start-up)
# are imported by the functions that run it, so that the jobs that only read and write tables
# (the checked sheet, the cohort table, the validation table, the draws of the verification)
# start without them.
if TYPE_CHECKING:
    from rtsa.geometry.shoulder import GeometrySettings, RadiographInput



def read_shoulder_sheet(path) -> pd.DataFrame:
    """The shoulder sheet, checked: ids, side, sex, indication, glenosphere, numbers."""
    from rtsa.geometry.segmentation import UNITS as SEGMENTATION_UNITS

    df = read_table(path, SHEET_COLUMNS, "shoulder_id", purpose="shoulders")
    for col, allowed in (("side", {"L", "R"}), ("sex", {"F", "M"}), ("indication", INDICATIONS),
                         ("glenosphere", {"concentric", "eccentric"})):
        bad = df[~df[col].isin(allowed)]
        if len(bad):
            raise InputDataError(path, f"shoulder_id {bad.iloc[0]['shoulder_id']}: column {col} must be one of "
                                       f"{sorted(allowed)}, got {bad.iloc[0][col]!r}")
    df = numeric_columns(df, ["age_years", "height_cm", "weight_kg"] + (["bmi_kg_m2"] if "bmi_kg_m2" in df else []),
                         path, "shoulder_id")
    if "bmi_kg_m2" not in df:
        df["bmi_kg_m2"] = np.nan
    df["bmi_kg_m2"] = df["bmi_kg_m2"].fillna(df["weight_kg"] / (df["height_cm"] / 100.0) ** 2)
    for col, default in (("exclude", "no"), ("exclusion_reason", ""), ("segmentation_unit", "")):
        if col not in df:
            df[col] = default
    df["segmentation_unit"] = df["segmentation_unit"].str.lower()
    bad = df[~df["segmentation_unit"].isin({"", *SEGMENTATION_UNITS})]
    if len(bad):
        raise InputDataError(path, f"shoulder_id {bad.iloc[0]['shoulder_id']}: column segmentation_unit must be "
                                   f"empty (geometry.segmentation_unit) or one of {list(SEGMENTATION_UNITS)}, "
                                   f"got {bad.iloc[0]['segmentation_unit']!r}")
    df["excluded"] = df["exclude"].str.lower().isin({"yes", "true", "1", "y"})
    return df


def load_humerus(path, *, threshold_hu: float, n_nodes: int | None, stl_orientation: str, ct_series: str = "",
                 surface: str = "threshold"):
    """A CT series folder -> humerus mesh; an ``.stl`` file is checked (closed, head at +z:
    :mod:`rtsa.geometry.stl`) and decimated. ``threshold_hu``: config geometry.bone_threshold_hu;
    ``surface``: geometry.surface_level (:mod:`rtsa.geometry.mesh`; the stage passes it);
    ``n_nodes``: geometry.mesh_nodes (None: as given); ``stl_orientation``: geometry.stl_orientation;
    ``ct_series``: the sheet's
    ``ct_series`` cell, the series of a folder with several (:func:`rtsa.io.ct.select_series`;
    empty: its rule)."""
    from rtsa.geometry.mesh import ct_to_mesh, decimate
    from rtsa.geometry.stl import read_humerus_stl
    from rtsa.io import read_ct_series

    path = Path(path)
    if path.suffix.lower() == ".stl":
        mesh = read_humerus_stl(path, stl_orientation=stl_orientation)
        if n_nodes is not None and len(mesh.vertices) > n_nodes:
            mesh = decimate(mesh, n_nodes)
        return mesh
    return ct_to_mesh(read_ct_series(path, series=ct_series), threshold_hu, n_nodes, surface=surface)


def ct_series_of(row) -> str:
    """The sheet row's ``ct_series`` cell ("" when the sheet has no such column or it is empty)."""
    v = row.get("ct_series", "") if hasattr(row, "get") else ""
    return "" if v is None or (isinstance(v, float) and np.isnan(v)) else str(v).strip()


def calibration_spacing(dicom_path) -> tuple[float, float] | None:
    """(row, column) spacing in mm with which ImageJ / Fiji calibrates a DICOM: PixelSpacing,
    else ImagerPixelSpacing (None: neither)."""
    from rtsa.io import open_dicom

    ds = open_dicom(dicom_path)
    for tag in ("PixelSpacing", "ImagerPixelSpacing"):
        v = ds.get(tag)
        if v is not None and len(v) == 2 and all(float(x) > 0 for x in v):
            return float(v[0]), float(v[1])
    return None


def load_radiograph(dicom_path, segmentation_path, *, postop: bool, spacing_tag: str, spacing_fallback: bool,
                    device_correction: float, min_contour_points: int, segmentation_unit: str) -> RadiographInput:
    """A radiograph's segmentation in image mm; the spacing arguments are config ``magnification``'s
    (as the geometry rule passes them), ``min_contour_points`` is geometry.min_contour_points,
    ``segmentation_unit`` the unit of the CSV's X, Y (px | mm; :mod:`rtsa.geometry.segmentation`;
    :func:`run_shoulder` passes the sheet's or geometry.segmentation_unit)."""
    from rtsa.geometry.segmentation import read_segmentation
    from rtsa.geometry.shoulder import RadiographInput
    from rtsa.io import read_radiograph

    rad = read_radiograph(dicom_path, spacing_tag, spacing_fallback, device_correction)
    seg = read_segmentation(segmentation_path, required=(0, 1, 2, 3, 4, 5) if postop else (0, 1),
                            min_contour_points=min_contour_points)
    calib = calibration_spacing(dicom_path) if segmentation_unit == "mm" else None
    seg = seg.to_pixels(segmentation_unit, calib, rad.rows, rad.columns, str(dicom_path))
    sp = rad.spacing_mm
    return RadiographInput(
        humerus=seg.mm(0, sp), clavicle=seg.mm(1, sp),
        component_edges=(seg.mm(2, sp), seg.mm(3, sp)) if postop else None,
        anchor_edges=(seg.mm(4, sp), seg.mm(5, sp)) if postop else None,
        path=str(segmentation_path), spacing_mm=tuple(sp), spacing_source=rad.spacing_source,
    )


def segmentation_unit(row: dict, settings: GeometrySettings) -> str:
    """The unit of a shoulder's segmentation CSVs: the sheet's segmentation_unit cell, else
    geometry.segmentation_unit."""
    v = str(row.get("segmentation_unit", "") or "").strip().lower()
    return v if v and v != "nan" else settings.segmentation_unit


def radiograph_kwargs(row: dict, radiograph_kw: dict, settings: GeometrySettings) -> dict:
    """:func:`load_radiograph`'s reader arguments for this shoulder (with its segmentation unit)."""
    return {**radiograph_kw, "segmentation_unit": segmentation_unit(row, settings)}


def load_shoulder(row: dict, root, settings: GeometrySettings, *, threshold_hu: float, radiograph_kw: dict):
    """A shoulder's inputs from its sheet row (paths relative to ``root``): (mesh, preoperative,
    postoperative radiograph input; None for the virtual surgery). Arguments as :func:`run_shoulder`."""
    root = Path(root)
    kw = radiograph_kwargs(row, radiograph_kw, settings)
    mesh = load_humerus(root / row["ct"], threshold_hu=threshold_hu, n_nodes=settings.mesh_nodes,
                        stl_orientation=settings.stl_orientation, ct_series=ct_series_of(row),
                        surface=settings.surface_level)
    pre = load_radiograph(root / row["preop_radiograph"], root / row["preop_segmentation"], postop=False,
                          min_contour_points=settings.min_contour_points, **kw)
    post = None
    if not settings.virtual_surgery:
        post = load_radiograph(root / row["postop_radiograph"], root / row["postop_segmentation"], postop=True,
                               min_contour_points=settings.min_contour_points, **kw)
    return mesh, pre, post


def run_shoulder(row: dict, root, settings: GeometrySettings, *, threshold_hu: float, radiograph_kw: dict,
                 parallax: dict | None = None, model=None):
    """One shoulder from its sheet row (paths relative to ``root``) -> (result, mesh).

    ``threshold_hu`` is config geometry.bone_threshold_hu, ``radiograph_kw`` the spacing arguments
    of :func:`load_radiograph` (config magnification.spacing_tag, spacing_fallback, device_correction),
    ``parallax`` config geometry.parallax (None or correct false: the thesis's method; true: the
    clavicle contours corrected to the joint plane, :mod:`rtsa.geometry.parallax`; the virtual
    surgery, one film, is never corrected). ``model``: the humerus model of this shoulder's CT
    already built with ``settings`` (:func:`rtsa.geometry.shoulder.humerus_model`; not with the
    parallax correction)."""
    from rtsa.geometry.parallax import check_config, films_of, measure_with_parallax
    from rtsa.geometry.shoulder import measure_shoulder

    root = Path(root)
    mesh, pre, post = load_shoulder(row, root, settings, threshold_hu=threshold_hu, radiograph_kw=radiograph_kw)
    par = check_config(parallax)
    if par is not None and post is not None:
        if model is not None:
            raise ValueError("run_shoulder: a prebuilt model is not passed to the parallax-corrected measurement")
        res = measure_with_parallax(mesh, pre, post, films_of(row, root, {"preop": pre, "postop": post}),
                                    side=row["side"], glenosphere=row["glenosphere"], settings=settings,
                                    depth_mm=par["clavicle_depth_mm"])
    else:
        res = measure_shoulder(mesh, pre, post, side=row["side"], glenosphere=row["glenosphere"], settings=settings,
                               model=model)
    res["shoulder_id"] = row["shoulder_id"]
    res["patient_id"] = row["patient_id"]
    res["segmentation_unit"] = segmentation_unit(row, settings)
    res["pixel_spacing"] = {name: {"spacing_mm": list(r.spacing_mm), "source": r.spacing_source}
                            for name, r in (("preop", pre), ("postop", post)) if r is not None}
    return res, mesh


def cohort_tables(sheet: pd.DataFrame, results: dict) -> tuple[pd.DataFrame, pd.DataFrame]:
    """cohort.tsv (contract columns) and exclusions.tsv from the sheet and the per-shoulder results."""
    rows, excl = [], []
    for r in sheet.itertuples(index=False):
        if r.excluded:
            excl.append({"shoulder_id": r.shoulder_id, "patient_id": r.patient_id, "stage": "sheet",
                         "reason": r.exclusion_reason or "flagged in the shoulder sheet"})
            continue
        res = results.get(r.shoulder_id)
        if res is None:
            excl.append({"shoulder_id": r.shoulder_id, "patient_id": r.patient_id, "stage": "geometry",
                         "reason": "no geometry result"})
            continue
        if not res["converged"]:
            excl.append({"shoulder_id": r.shoulder_id, "patient_id": r.patient_id, "stage": "geometry",
                         "reason": "fit did not converge: " + "; ".join(res.get("not_converged_detail")
                                                                         or res["not_converged"])})
            continue
        row = {c: getattr(r, c) for c in COVARIATES}
        row.update(res["results"])
        row.update({"magnification_preop_pct": res["preop_fit"]["magnification_pct"],
                    "magnification_postop_pct": res["postop_fit"]["magnification_pct"],
                    "clavicle_ratio": res["clavicle_fit"]["mutual_magnification"],
                    "iou_preop": res["preop_fit"]["iou"], "iou_postop": res["postop_fit"]["iou"],
                    "iou_clavicle": res["clavicle_fit"]["iou"]})
        cut = (res.get("resection") or {}).get("fitted") or {}
        row.update({"cut_below_centre_mm": cut.get("below_centre_mm", np.nan),
                    "cut_angle_deg": cut.get("angle_deg", np.nan)})
        rows.append(row)
    cohort = pd.DataFrame(rows, columns=COHORT_COLUMNS)
    for c in ("age_years", "height_cm"):
        cohort[c] = cohort[c].astype(float)
    return cohort, pd.DataFrame(excl, columns=["shoulder_id", "patient_id", "stage", "reason"])


def validation_table(cohort: pd.DataFrame, truth: pd.DataFrame) -> pd.DataFrame:
    """Per shoulder measured minus true for every output, then mean, SD and max |error| rows."""
    t = truth.set_index("shoulder_id")
    rows = []
    for r in cohort.itertuples(index=False):
        row = {"shoulder_id": r.shoulder_id}
        for c in OUTPUT_COLUMNS:
            row[f"{c}_measured"] = getattr(r, c)
            row[f"{c}_true"] = float(t.loc[r.shoulder_id, c])
            row[f"{c}_error"] = getattr(r, c) - float(t.loc[r.shoulder_id, c])
        rows.append(row)
    df = pd.DataFrame(rows)
    err = [f"{c}_error" for c in OUTPUT_COLUMNS]
    summary = []
    for name, fn in (("mean", lambda x: x.mean()), ("sd", lambda x: x.std(ddof=1)),
                     ("mean_abs", lambda x: x.abs().mean()), ("max_abs", lambda x: x.abs().max())):
        summary.append({"shoulder_id": f"summary_{name}", **{c: fn(df[c]) for c in err}})
    return pd.concat([df, pd.DataFrame(summary)], ignore_index=True)


# the demo's conditions the validation is grouped by (ground-truth column: bin edges, None: its
# categories; a column the truth lacks, as the analytic demo's, is left out): the surgeon's cut below
# the articular margin and the tuberosity's gap below the apex [mm] over the demo's ranges
# (config demo.geometry), the head's shape (rtsa.demo.pathology)
VALIDATION_GROUPS = {"neck_cut_depth_mm": (0.0, 4.0, 8.0, 12.0), "tuberosity_gap_mm": (0.0, 1.5, 4.0, 12.0),
                     "head_shape": None}
VALIDATION_COMPONENTS = ("cor_medial_mm", "cor_inferior_mm", "prolongation_axial_mm", "prolongation_lateral_mm")


def validation_by_condition(validation: pd.DataFrame, truth: pd.DataFrame, groups: dict) -> pd.DataFrame:
    """The per-shoulder errors of :func:`validation_table` grouped by the demo's conditions: for each
    ``groups`` entry (a ground-truth column and its bin edges, or ``None`` for a column of
    categories; a column the truth lacks is left out) and each of its groups, the number of shoulders and per component the mean error
    (bias), the mean absolute error and the largest absolute error; first the row of all shoulders.
    A bin is [low, high) (the last one holds its upper edge)."""
    per = validation[~validation["shoulder_id"].astype(str).str.startswith("summary_")]
    t = truth.set_index("shoulder_id")
    rows = []

    def row(condition, group, sel):
        out = {"condition": condition, "group": group, "n": int(len(sel))}
        for c in VALIDATION_COMPONENTS:
            e = sel[f"{c}_error"].astype(float)
            out[f"{c}_bias"] = float(e.mean()) if len(e) else np.nan
            out[f"{c}_mae"] = float(e.abs().mean()) if len(e) else np.nan
            out[f"{c}_max_abs"] = float(e.abs().max()) if len(e) else np.nan
        return out

    rows.append(row("all", "all", per))
    for column, edges in groups.items():
        if column not in t.columns:
            continue
        values = t.loc[per["shoulder_id"], column].to_numpy()
        if edges is None:
            for g in sorted(pd.unique(values).astype(str)):
                rows.append(row(column, g, per[values.astype(str) == g]))
            continue
        e = [float(x) for x in edges]
        for k, (lo, hi) in enumerate(zip(e[:-1], e[1:])):
            last = k == len(e) - 2
            sel = (values >= lo) & ((values <= hi) if last else (values < hi))
            rows.append(row(column, f"{lo:g}-{hi:g}", per[sel]))
        outside = (values < e[0]) | (values > e[-1])
        if outside.any():
            rows.append(row(column, f"outside {e[0]:g}-{e[-1]:g}", per[outside]))
    return pd.DataFrame(rows)


def magnification_range_from_statistics(path) -> tuple[float, float]:
    """Observed (min, max) magnification [%] of the magnification study's statistics.tsv."""
    from rtsa.magnification import targets as magnification_targets

    st = magnification_targets.STATISTICS.read(path)
    row = st[(st["name"] == "magnification") & (st["groups"].astype(str) == "all")]
    if row.empty:
        raise InputDataError(path, "no row name=magnification, groups=all (the study's descriptive statistics)")
    lo, hi = float(row["min"].iloc[0]), float(row["max"].iloc[0])
    if not (np.isfinite(lo) and np.isfinite(hi) and hi >= lo):
        raise InputDataError(path, f"magnification min/max are not a range: {lo}, {hi}")
    return lo, hi


def settings_from_config(cfg: dict, statistics_path=None, **override) -> GeometrySettings:
    """GeometrySettings from the config's ``geometry`` block; an empty magnification range is
    taken from the magnification study's statistics table."""
    from rtsa.geometry.shoulder import GeometrySettings

    kw = dict(override)
    rng = list(cfg["magnification_range_pct"] or [])
    if "magnification_range_pct" not in kw:
        if len(rng) == 2:
            kw["magnification_range_pct"] = (float(rng[0]), float(rng[1]))
        elif statistics_path is not None:
            kw["magnification_range_pct"] = magnification_range_from_statistics(statistics_path)
        else:
            raise ValueError("geometry.magnification_range_pct is empty and no magnification statistics were given")
    cfg = {k: v for k, v in cfg.items() if k != "magnification_range_pct"}
    return GeometrySettings.from_config(cfg, **kw)




def checked_sheet(path, root=None, *, plausibility: dict) -> pd.DataFrame:
    """The shoulder sheet, checked, with its file columns joined to ``root`` (default: the
    sheet's folder); a missing file is an input error naming the shoulder and the file. A shoulder
    whose height, weight or age lies outside its range of ``plausibility`` (config plausibility)
    is excluded with the value and the range as its reason."""
    df = read_shoulder_sheet(path)
    for i, r in df.iterrows():
        why = None if r["excluded"] else covariate_problem(r.to_dict(), plausibility)
        if why:
            df.loc[i, "excluded"] = True
            df.loc[i, "exclude"] = "yes"  # so that readers of the checked sheet see it too
            df.loc[i, "exclusion_reason"] = f"shoulder sheet: {why}"
    root = Path(root) if root else Path(path).parent
    for c in FILE_COLUMNS:
        df[c] = [str(root / v) for v in df[c]]
    for r in df[~df["excluded"]].itertuples(index=False):
        for c in FILE_COLUMNS:
            if not Path(getattr(r, c)).exists():
                raise InputDataError(path, f"shoulder_id {r.shoulder_id}: {c} {getattr(r, c)} does not exist")
    return df


def compare_search(row: dict, root, settings: GeometrySettings, *, threshold_hu: float,
                   radiograph_kw: dict) -> pd.DataFrame:
    """The same shoulder with the pruned and the exhaustive search: chosen views,
    magnifications, IoUs, outputs and CPU seconds (shows the pruning keeps the optimum)."""
    import dataclasses
    import time

    rows = []
    for search in ("pruned", "exhaustive"):
        s = dataclasses.replace(settings, search=search)
        t0 = time.process_time()
        res, _ = run_shoulder(row, root, s, threshold_hu=threshold_hu, radiograph_kw=radiograph_kw)
        rows.append({"shoulder_id": row["shoulder_id"], "search": search, "cpu_s": time.process_time() - t0,
                     **{f"{w}_{k}": res[f"{w}_fit"][k] for w in ("preop", "postop")
                        for k in ("view_angle_deg", "magnification_pct", "iou", "n_fits")},
                     **res["results"]})
    return pd.DataFrame(rows)


def job_arguments(params, inputs) -> tuple[dict, GeometrySettings, dict]:
    """What a job of one shoulder of the checked sheet (workflow/rules/geometry.smk, the
    uncertainty refits) passes to :func:`run_shoulder` / :func:`compare_search`: the sheet row with
    the shoulder's files, and of the job's :class:`~rtsa.geometry.run.GeometryRun` (its rule's
    ``params``, the ``statistics`` input) the settings and the readers' keyword arguments."""
    from rtsa.geometry.run import geometry_run

    row = dict(params.row)
    row.update({k: inputs[k] for k in FILE_COLUMNS})
    run = geometry_run(params.settings, inputs.get("statistics"), params.threshold_hu, radiograph_kw=params.radiograph)
    return row, run.settings(), run.run_kw()
