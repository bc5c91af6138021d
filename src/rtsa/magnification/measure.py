"""Radiographic magnification from the edges of the cylindrical humeral body (thesis 4.1).

An observer clicks points on the lateral and on the medial edge of the component's cylinder.
Each edge becomes a line (total least squares, so vertical edges are as good as any); the
projected diameter is the mean perpendicular distance between the two lines, taken at the
clicked points: the distance of every lateral point to the medial line and of every medial
point to the lateral line, averaged (Fig. 35). Magnification (eq. 1):

    M [%] = (measured / true - 1) * 100
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from rtsa.errors import InputDataError
from rtsa.lines import angle_between_deg, fit_line
from rtsa.magnification.annotations import list_annotations, read_edge_annotation
from rtsa.io import read_radiograph, read_radiograph_sheet
from rtsa.plausibility import covariate_problem, points_outside_image, range_problem


def edge_diameter(lateral, medial) -> tuple[float, float]:
    """Mean perpendicular distance between the lateral and the medial edge lines.

    Returns (diameter, angle between the edges in degrees), in the units of the points.
    """
    lat = np.atleast_2d(np.asarray(lateral, dtype=float))
    med = np.atleast_2d(np.asarray(medial, dtype=float))
    lat_line, med_line = fit_line(lat), fit_line(med)
    distances = np.concatenate([med_line.distance(lat), lat_line.distance(med)])
    return float(distances.mean()), angle_between_deg(lat_line, med_line)


def magnification_pct(measured, true):
    """Eq. (1): M [%] = (measured / true - 1) * 100; 0 % means image size equals object size."""
    measured = np.asarray(measured, dtype=float)
    if np.any(np.asarray(true) <= 0):
        raise ValueError("the true dimension must be positive")
    return (measured / true - 1.0) * 100.0


def pixels_to_mm(points_px, spacing_mm: tuple[float, float]) -> np.ndarray:
    """Convert (X = column, Y = row) pixel coordinates to mm with (row, column) spacing."""
    pts = np.atleast_2d(np.asarray(points_px, dtype=float))
    row_spacing, col_spacing = spacing_mm
    return pts * np.array([col_spacing, row_spacing])


# --------------------------------------------------------------------------------------
# The study: every image and observer of a sheet -> per-reading table and exclusions
# --------------------------------------------------------------------------------------


def _exclusion(image_id, reason, observer="") -> dict:
    """A row of the exclusions table (observer "" for the whole image)."""
    return {"image_id": image_id, "observer": observer, "reason": reason}


def _image_spacings(sheet: pd.DataFrame, images_dir: Path, exclusions: list[dict], *, spacing_tag: str,
                    spacing_fallback: bool, device_correction: float,
                    plausibility: dict) -> dict[str, tuple[tuple[float, float], str, tuple[int, int]]]:
    """Pixel spacing (row, column mm), its source and the image size (rows, columns) of every
    image that stays in the study.

    An image flagged in the sheet, with a covariate missing (height, weight, age) or outside its
    plausible range, or whose DICOM cannot be read, is truncated or lacks the spacing is added to
    ``exclusions`` instead."""
    spacing: dict[str, tuple[tuple[float, float], str, tuple[int, int]]] = {}
    for row in sheet.itertuples(index=False):
        if row.exclude:
            exclusions.append(_exclusion(row.image_id, f"flagged in the sheet: {row.exclusion_reason or 'excluded'}"))
            continue
        for col, label in (("height_cm", "height"), ("weight_kg", "weight"), ("age", "age")):
            if pd.isna(getattr(row, col)):
                exclusions.append(_exclusion(row.image_id, f"{label} not documented in the sheet"))
                break
        else:
            implausible = covariate_problem(row._asdict(), plausibility)
            if implausible:
                exclusions.append(_exclusion(row.image_id, f"sheet: {implausible}"))
                continue
            try:
                rg = read_radiograph(
                    images_dir / row.file,
                    spacing_tag=spacing_tag,
                    fallback=spacing_fallback,
                    device_correction=device_correction,
                )
            except InputDataError as exc:
                exclusions.append(_exclusion(row.image_id, str(exc)))
                continue
            spacing[row.image_id] = (rg.spacing_mm, rg.spacing_source, (rg.rows, rg.columns))
    return spacing


def _reading(path: Path, image_id: str, observer: str, spacing: tuple[tuple[float, float], str], *,
             true_diameter_mm: float, min_points_per_edge: int,
             max_edge_angle_deg: float, plausibility: dict) -> tuple[dict | None, str | None]:
    """One observer's reading of one image: (reading, None), or (None, why it is excluded)."""
    try:
        ann = read_edge_annotation(path, min_points=min_points_per_edge)
    except InputDataError as exc:
        return None, str(exc)
    sp, source, (rows, columns) = spacing
    outside = points_outside_image(np.vstack([ann.lateral_px, ann.medial_px]), rows, columns)
    if outside:
        return None, f"{path}: {outside}"
    lat_mm, med_mm = pixels_to_mm(ann.lateral_px, sp), pixels_to_mm(ann.medial_px, sp)
    try:
        diameter, angle = edge_diameter(lat_mm, med_mm)
    except ValueError as exc:
        return None, f"{path}: {exc}"
    if angle > max_edge_angle_deg:
        return None, f"{path}: the edges are {angle:.1f} deg from parallel (limit {max_edge_angle_deg} deg)"
    m_pct = float(magnification_pct(diameter, true_diameter_mm))
    implausible = range_problem("magnification", m_pct, plausibility["magnification_pct"], "%", "magnification_pct")
    if implausible:
        return None, f"{path}: {implausible} (are the points in pixels?)"
    return {
        "image_id": image_id,
        "observer": observer,
        "diameter_mm": diameter,
        "magnification_pct": m_pct,
        "edge_angle_deg": angle,
        "spacing_mm": sp[1],
        "spacing_source": source,
    }, None


def _readings(sheet: pd.DataFrame, annotations_dir, spacing: dict, exclusions: list[dict], **reading_kw) -> list[dict]:
    """Every annotation's reading (see :func:`_reading`), in the annotations' sorted order.

    Annotations of an image that is not in the sheet and bad readings go to ``exclusions``;
    those of an excluded image (no spacing) are skipped."""
    known = set(sheet["image_id"])
    readings = []
    dirs = [annotations_dir] if isinstance(annotations_dir, (str, Path)) else list(annotations_dir)
    for path in sorted((p for d in dirs for p in list_annotations(d)), key=lambda p: (p.parent.name, p.stem)):
        image_id, observer = path.parent.name, path.stem
        if image_id not in known:
            why = f"{path}: annotation of an image that is not in the sheet"
            exclusions.append(_exclusion(image_id, why, observer))
            continue
        if image_id not in spacing:
            continue  # the image itself is excluded
        reading, why = _reading(path, image_id, observer, spacing[image_id], **reading_kw)
        if why is not None:
            exclusions.append(_exclusion(image_id, why, observer))
            continue
        readings.append(reading)
    return readings


def _per_image_table(readings: list[dict], sheet: pd.DataFrame) -> pd.DataFrame:
    """The readings with the sheet's patient_id, sorted by image and observer."""
    per_image = pd.DataFrame(
        readings,
        columns=["image_id", "observer", "diameter_mm", "magnification_pct", "edge_angle_deg",
                 "spacing_mm", "spacing_source"],
    )
    per_image = per_image.merge(sheet[["image_id", "patient_id"]], on="image_id", how="left")
    per_image = per_image[["image_id", "patient_id", "observer", "diameter_mm", "magnification_pct",
                           "edge_angle_deg", "spacing_mm", "spacing_source"]]
    return per_image.sort_values(["image_id", "observer"]).reset_index(drop=True)


def measure_study(
    sheet_path,
    images_dir,
    annotations_dir,
    *,
    true_diameter_mm: float,
    spacing_tag: str,
    spacing_fallback: bool,
    device_correction: float,
    min_points_per_edge: int,
    max_edge_angle_deg: float,
    plausibility: dict,
):
    """Measure every annotated reading of the study (``plausibility``: config plausibility).

    ``annotations_dir`` is one folder of ``<image_id>/<observer>.csv`` or a list of them (the
    manual observers' and the automatic reading's, :mod:`rtsa.magnification.autoread`).

    Returns ``(sheet, per_image, exclusions)``:

    * sheet: the typed radiograph sheet;
    * per_image: one row per image and observer (image_id, patient_id, observer,
      diameter_mm, magnification_pct, edge_angle_deg, spacing_mm, spacing_source);
    * exclusions: image_id, observer ("" for the whole image), reason; bad input ends here
      with its reason, never as a silent number.

    The cohort (main observer, included images) is :func:`cohort_table`.
    """
    sheet = read_radiograph_sheet(sheet_path)
    exclusions: list[dict] = []
    spacing = _image_spacings(sheet, Path(images_dir), exclusions, spacing_tag=spacing_tag,
                              spacing_fallback=spacing_fallback, device_correction=device_correction,
                              plausibility=plausibility)
    readings = _readings(sheet, annotations_dir, spacing, exclusions, true_diameter_mm=true_diameter_mm,
                         min_points_per_edge=min_points_per_edge, max_edge_angle_deg=max_edge_angle_deg,
                         plausibility=plausibility)
    per_image = _per_image_table(readings, sheet)
    excl = pd.DataFrame(exclusions, columns=["image_id", "observer", "reason"])
    return sheet, per_image, excl


def _chosen_readings(per_image, main_observer: str, readings: str, auto_observer: str | None) -> pd.DataFrame:
    """The reading of each image the cohort uses (config ``magnification.readings``)."""
    if readings not in ("manual", "auto", "auto_where_missing"):
        raise ValueError(f"readings must be manual, auto or auto_where_missing, got {readings!r}")
    if readings != "manual" and not auto_observer:
        raise ValueError(f"readings = {readings} needs the automatic reading's observer name")
    main = per_image[per_image["observer"] == main_observer]
    auto = per_image[per_image["observer"] == auto_observer] if auto_observer else main.iloc[:0]
    if readings == "manual":
        return main
    if readings == "auto":
        return auto
    return pd.concat([main, auto[~auto["image_id"].isin(main["image_id"])]], ignore_index=True)


def cohort_table(sheet, per_image, exclusions, main_observer: str, *, readings: str, auto_observer: str):
    """One row per included image: its reading (``readings``: the main observer's, as the thesis;
    ``auto``: the detector's; ``auto_where_missing``: the main observer's, else the detector's)
    with the sheet's covariates and the ``observer`` whose reading it is.

    An image without a valid chosen reading is added to the exclusions (returned) with the reason.
    """
    main = _chosen_readings(per_image, main_observer, readings, auto_observer)
    readers = {"manual": [main_observer], "auto": [auto_observer],
               "auto_where_missing": [main_observer, auto_observer]}[readings]
    excluded_images = set(exclusions.loc[exclusions["observer"] == "", "image_id"])
    extra = []
    for image_id in sheet["image_id"]:
        if image_id in excluded_images or image_id in set(main["image_id"]):
            continue
        whys = []
        for who in readers:
            why = exclusions[(exclusions["image_id"] == image_id) & (exclusions["observer"] == who)]
            whys.append(f"no valid reading of '{who}' ({why['reason'].iloc[0]})" if len(why)
                        else f"not annotated by '{who}'")
        if readings == "manual":
            why = exclusions[(exclusions["image_id"] == image_id) & (exclusions["observer"] == main_observer)]
            reason = (
                f"no valid reading of the main observer ({why['reason'].iloc[0]})"
                if len(why)
                else f"not annotated by the main observer '{main_observer}'"
            )
        else:
            reason = "; ".join(whys)
        extra.append({"image_id": image_id, "observer": "", "reason": reason})
    exclusions = pd.concat([exclusions, pd.DataFrame(extra, columns=exclusions.columns)], ignore_index=True)
    cohort = sheet[["image_id", "patient_id", "sex", "age", "height_cm", "weight_kg"]].merge(
        main[["image_id", "diameter_mm", "magnification_pct"]], on="image_id", how="inner"
    )
    if readings != "manual":  # which reading each row is (the thesis's cohort has one reader)
        cohort = cohort.merge(main[["image_id", "observer"]], on="image_id", how="left")
    return cohort.reset_index(drop=True), exclusions
