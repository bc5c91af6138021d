"""Operators' segmentation CSVs of the geometry study (thesis 4.2.2).

One CSV per radiograph, ``<shoulder>/preop.csv`` and ``<shoulder>/postop.csv``, a Fiji
multi-point CSV (:mod:`rtsa.io.fiji`) whose ``Counter`` names the structure:

====== =====================================================================
Counter structure
====== =====================================================================
0      humerus contour (points in order along the outline, closed implicitly)
1      clavicle contour (same)
2      humeral component, one edge of its cylindrical body (postop)
3      humeral component, the other edge (postop)
4      glenosphere anchor, one edge of its cylinder (postop)
5      glenosphere anchor, the other edge (postop)
====== =====================================================================

Coordinates are converted to image mm as (X * column spacing, -Y * row spacing): x to the
image's right (the patient's left on an AP view), y up.

Units (config ``geometry.segmentation_unit``, per shoulder the sheet's optional
``segmentation_unit`` column): ``px`` - X, Y in pixels, as Fiji measures an uncalibrated image;
``mm`` - X, Y in mm, as Fiji reports them by default for a calibrated DICOM (ImageJ calibrates
with the file's PixelSpacing, 0028,0030, or else ImagerPixelSpacing, 0018,1164). Points in mm
are converted back to pixels with that same spacing of the radiograph's DICOM, and then to
image mm with the pixel spacing the method uses (config ``magnification.spacing_tag``).
Every point must lie in the image, 0 <= X <= Columns and 0 <= Y <= Rows in pixels; the first
that does not is an input error naming the file, its data row, its counter and the image size
(a CSV in mm read as pixels fits the image, but one in pixels read as mm mostly does not).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtsa.errors import InputDataError
from rtsa.io import read_points
from rtsa.geometry.overlap import check_contour

STRUCTURES = {0: "humerus", 1: "clavicle", 2: "component_edge_a", 3: "component_edge_b",
              4: "anchor_edge_a", 5: "anchor_edge_b"}


UNITS = ("px", "mm")


@dataclass
class Segmentation:
    path: str
    points_px: dict  # counter -> (n, 2) pixels (as read: in the file's unit until to_pixels)
    data_rows: dict | None = None  # counter -> (n,) 1-based data rows of the file

    def mm(self, counter: int, spacing_mm: tuple[float, float]) -> np.ndarray:
        p = self.points_px[counter]
        return np.column_stack([p[:, 0] * spacing_mm[1], -p[:, 1] * spacing_mm[0]])

    def to_pixels(self, unit: str, calibration_mm: tuple[float, float] | None, rows: int, columns: int,
                  image: str = "") -> "Segmentation":
        """The points in pixels (``unit`` mm: divided by the DICOM's calibration spacing (row,
        column) in mm), checked to lie in the image of ``rows`` x ``columns`` pixels (module doc)."""
        if unit not in UNITS:
            raise InputDataError(self.path, f"segmentation unit must be one of {list(UNITS)}, got {unit!r} "
                                            "(geometry.segmentation_unit or the sheet's segmentation_unit column)")
        if unit == "mm":
            if calibration_mm is None:
                raise InputDataError(self.path, f"points in mm, but the radiograph {image} has neither PixelSpacing "
                                                "nor ImagerPixelSpacing to convert them to pixels")
            pts = {k: p / np.array([calibration_mm[1], calibration_mm[0]]) for k, p in self.points_px.items()}
        else:
            pts = {k: p.copy() for k, p in self.points_px.items()}
        first = None
        for k, p in pts.items():
            bad = (p[:, 0] < 0) | (p[:, 0] > columns) | (p[:, 1] < 0) | (p[:, 1] > rows)
            if bad.any():
                i = int(np.argmax(bad))
                row = int(self.data_rows[k][i]) if self.data_rows is not None else i + 1
                if first is None or row < first[0]:
                    x, y = self.points_px[k][i]
                    first = (row, k, x, y, p[i])
        if first is not None:
            row, k, x, y, q = first
            conv = f" = ({q[0]:.1f}, {q[1]:.1f}) px" if unit == "mm" else ""
            raise InputDataError(self.path, f"point of data row {row} (Counter {k}, {STRUCTURES[k]}) at X={x:g}, "
                                            f"Y={y:g} {unit}{conv} lies outside the image ({columns} x {rows} px"
                                            f"{' of ' + image if image else ''}); is the unit right? (segmentation "
                                            f"unit {unit}: geometry.segmentation_unit or the sheet's "
                                            "segmentation_unit column)")
        return Segmentation(self.path, pts, self.data_rows)


def read_segmentation(path, required=(0, 1), *, min_contour_points: int, min_edge_points: int = 2) -> Segmentation:
    """The points of a segmentation CSV by structure; the ``required`` structures present, each
    contour of at least ``min_contour_points`` (config geometry.min_contour_points) and each
    implant edge of at least ``min_edge_points`` (two define its line)."""
    points = read_points(path, "segmentation", require_counter=True)
    path, ctr = points.path, points.counter
    unknown = sorted(set(ctr) - set(STRUCTURES))
    if unknown:
        raise InputDataError(path, f"unknown Counter value(s) {unknown}; allowed {sorted(STRUCTURES)}")
    pts = {int(k): points.xy[ctr == k] for k in sorted(set(ctr))}
    data_rows = {int(k): np.flatnonzero(ctr == k) + 1 for k in sorted(set(ctr))}
    for k in required:
        if k not in pts:
            raise InputDataError(path, f"no points for Counter {k} ({STRUCTURES[k]})")
    for k, p in pts.items():
        if k in (0, 1):
            check_contour(p, path, STRUCTURES[k], min_contour_points)
        elif len(p) < min_edge_points:
            raise InputDataError(path, f"{len(p)} point(s) on {STRUCTURES[k]}, at least {min_edge_points} needed")
    return Segmentation(str(path), pts, data_rows)
