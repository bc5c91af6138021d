"""The annotation noise of the uncertainty stage and how a segmentation is perturbed by it.

* Click noise of the implant's edges: the magnification study's observers clicked points on
  the two edges of the humeral component's body, several observers on the same images; their
  scatter about the edges is the noise of a click perpendicular to an edge.
  :func:`edge_scatter` tabulates it per image, :func:`pooled_edge_sd` gives the pooled SD of a
  click (from the observers' disagreement on the diameter, see there) and
  :func:`within_edge_sd` the points' scatter about their own fitted line (total least squares,
  :func:`rtsa.lines.fit_line`; none with two points per edge).
* Contour-tracing noise of the humerus and clavicle outlines: a configured SD normal to the
  outline (config ``uncertainty.contour_noise_mm``, true size).

:func:`perturb_contour` moves each point of a closed outline along its local normal,
:func:`perturb_edge` each point of an edge perpendicular to that edge's fitted line.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import shapely

from rtsa.errors import InputDataError
from rtsa.lines import fit_line
from rtsa.magnification import read_edge_annotation
from rtsa.uncertainty import targets

EDGE_NOISE_COLUMNS = targets.EDGE_NOISE.columns


def diameter_gain(lateral_mm: np.ndarray, medial_mm: np.ndarray, h: float = 1e-3) -> float:
    """Sum of the squared sensitivities of the magnification study's diameter
    (:func:`rtsa.magnification.measure.edge_diameter`) to each click's offset perpendicular to
    its edge: var(diameter) = sigma^2 * this, for independent clicks of SD sigma. It is 2 / n for
    n clicks per edge at the same positions along both edges, and larger when the two edges'
    clicks lie at different positions (a noisy line extrapolated to the other edge's points)."""
    from rtsa.magnification import edge_diameter

    lat, med = np.asarray(lateral_mm, float), np.asarray(medial_mm, float)
    d0 = edge_diameter(lat, med)[0]
    ss = 0.0
    for which, pts in ((0, lat), (1, med)):
        nrm = fit_line(pts).normal
        for i in range(len(pts)):
            q = pts.copy()
            q[i] = q[i] + h * nrm
            d = edge_diameter(q, med)[0] if which == 0 else edge_diameter(lat, q)[0]
            ss += ((d - d0) / h) ** 2
    return float(ss)


def edge_scatter(per_image: pd.DataFrame, annotations_dir, *, exclude_observers,
                 min_points_per_edge: int) -> pd.DataFrame:
    """One row per image of the magnification study with the observers' scatter: the readings
    of the image, their mean points per edge, the diameters' mean and sum of squares about it
    [mm^2] (degrees of freedom readings - 1), and the edge points' residual sum of squares about
    their own total-least-squares lines (degrees of freedom points - 2 per edge; 0 for edges of
    two points, which a line passes through exactly), and the readings' mean
    :func:`diameter_gain` (``gain_ss``: var(diameter) / sigma^2 of a click).

    ``per_image`` is results/magnification/per_image.tsv (its readings passed the study's checks;
    ``spacing_mm`` is the pixel spacing they were measured with); ``annotations_dir`` holds
    ``<image_id>/<observer>.csv``. Readings of ``exclude_observers`` (the automatic reading) are
    left out: their scatter is not a person's click noise."""
    rows = []
    skip = set(exclude_observers)
    manual = per_image[~per_image["observer"].astype(str).isin(skip)]
    for image_id, grp in manual.groupby(manual["image_id"].astype(str), sort=True):
        n_pts, w_ss, w_dof, gains = [], 0.0, 0, []
        for r in grp.itertuples(index=False):
            path = Path(annotations_dir) / image_id / f"{r.observer}.csv"
            if not path.is_file():
                raise InputDataError(path, f"annotation of reading {image_id}/{r.observer} "
                                           "(a row of the magnification per-image table) not found")
            ann = read_edge_annotation(path, min_points=min_points_per_edge)
            gains.append(diameter_gain(np.asarray(ann.lateral_px, float) * float(r.spacing_mm),
                                       np.asarray(ann.medial_px, float) * float(r.spacing_mm)))
            for px in (ann.lateral_px, ann.medial_px):
                mm = np.asarray(px, float) * float(r.spacing_mm)
                line = fit_line(mm)
                res = (mm - line.point) @ line.normal
                n_pts.append(len(mm))
                w_ss += float(res @ res)
                w_dof += len(mm) - 2
        d = grp["diameter_mm"].to_numpy(float)
        rows.append({"image_id": image_id, "n_readings": len(d), "points_per_edge": float(np.mean(n_pts)),
                     "diameter_mean_mm": float(d.mean()), "diameter_ss_mm2": float(((d - d.mean()) ** 2).sum()),
                     "diameter_dof": len(d) - 1, "gain_ss": float(np.mean(gains)),
                     "within_ss_mm2": w_ss, "within_dof": w_dof})
    return pd.DataFrame(rows, columns=EDGE_NOISE_COLUMNS)


def pooled_edge_sd(table: pd.DataFrame, path=None) -> float:
    """SD of one click perpendicular to the edge [mm], from the observers' disagreement on the
    images several of them read. To first order a reading's diameter is a linear function of
    its clicks' offsets from the edges, so its variance is sigma^2 G with G the sum of the squared
    sensitivities (:func:`diameter_gain`, column ``gain_ss``; 2 / n for n clicks per edge at the
    same positions along both edges): sigma = SD_diameter / sqrt(G), with SD_diameter pooled over
    the images (sum of squares over degrees of freedom) and G their mean, weighted as the degrees
    of freedom (a table without ``gain_ss`` takes 2 / n, n the mean points per edge). It holds each observer's own
    offset from the edge as well as the scatter of the clicks (both part of an annotation's
    error), which the points' residuals about their own line cannot show (two points per edge
    leave none)."""
    use = table[table["diameter_dof"] > 0] if len(table) else table
    dof = float(use["diameter_dof"].sum()) if len(use) else 0.0
    if dof <= 0:
        raise InputDataError(path, "no image read by two or more observers: the click noise cannot be estimated")
    sd_d = np.sqrt(use["diameter_ss_mm2"].sum() / dof)
    if "gain_ss" in use.columns:
        gain = float(np.average(use["gain_ss"], weights=use["diameter_dof"]))
    else:
        gain = 2.0 / float(np.average(use["points_per_edge"], weights=use["diameter_dof"]))
    return float(sd_d / np.sqrt(gain))


def within_edge_sd(table: pd.DataFrame) -> float:
    """The clicks' residual SD about their own edge lines [mm] (NaN with two points per edge)."""
    dof = float(table["within_dof"].sum()) if len(table) else 0.0
    return float(np.sqrt(table["within_ss_mm2"].sum() / dof)) if dof > 0 else float("nan")


def outline_normals(points: np.ndarray) -> np.ndarray:
    """Unit normals of a closed outline at its points (perpendicular to the chord between the
    two neighbours)."""
    p = np.asarray(points, float)
    t = np.roll(p, -1, axis=0) - np.roll(p, 1, axis=0)
    t /= np.maximum(np.linalg.norm(t, axis=1, keepdims=True), 1e-12)
    return np.column_stack([t[:, 1], -t[:, 0]])


def perturb_contour(points: np.ndarray, sd: float, rng: np.random.Generator, *, tries: int = 50) -> np.ndarray:
    """The outline with each point moved along its local normal by N(0, sd). A draw whose
    outline crosses itself is drawn again (up to ``tries`` times; the operator would not click
    across a neighbour either)."""
    p = np.asarray(points, float)
    if sd <= 0:
        return p.copy()
    n = outline_normals(p)
    for _ in range(tries):
        out = p + n * rng.normal(0.0, sd, (len(p), 1))
        if shapely.LinearRing(out).is_simple:
            return out
    raise ValueError(f"no perturbation of a {len(p)}-point outline by SD {sd} mm in {tries} draws left it simple")


def perturb_edge(points: np.ndarray, sd: float, rng: np.random.Generator) -> np.ndarray:
    """The edge's points each moved perpendicular to the edge's fitted line by N(0, sd)."""
    p = np.asarray(points, float)
    if sd <= 0:
        return p.copy()
    return p + fit_line(p).normal * rng.normal(0.0, sd, (len(p), 1))


__all__ = ["diameter_gain", "edge_scatter", "pooled_edge_sd", "within_edge_sd", "outline_normals", "perturb_contour", "perturb_edge",
           "EDGE_NOISE_COLUMNS"]
