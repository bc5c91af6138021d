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
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtsa.errors import InputDataError
from rtsa.io.fiji import read_points
from rtsa.geometry.overlap import check_contour

STRUCTURES = {0: "humerus", 1: "clavicle", 2: "component_edge_a", 3: "component_edge_b",
              4: "anchor_edge_a", 5: "anchor_edge_b"}


@dataclass
class Segmentation:
    path: str
    points_px: dict  # counter -> (n, 2) pixels

    def mm(self, counter: int, spacing_mm: tuple[float, float]) -> np.ndarray:
        p = self.points_px[counter]
        return np.column_stack([p[:, 0] * spacing_mm[1], -p[:, 1] * spacing_mm[0]])


def read_segmentation(path, required=(0, 1), min_contour_points: int = 8, min_edge_points: int = 2) -> Segmentation:
    points = read_points(path, "segmentation", require_counter=True)
    path, ctr = points.path, points.counter
    unknown = sorted(set(ctr) - set(STRUCTURES))
    if unknown:
        raise InputDataError(path, f"unknown Counter value(s) {unknown}; allowed {sorted(STRUCTURES)}")
    pts = {int(k): points.xy[ctr == k] for k in sorted(set(ctr))}
    for k in required:
        if k not in pts:
            raise InputDataError(path, f"no points for Counter {k} ({STRUCTURES[k]})")
    for k, p in pts.items():
        if k in (0, 1):
            check_contour(p, path, STRUCTURES[k], min_contour_points)
        elif len(p) < min_edge_points:
            raise InputDataError(path, f"{len(p)} point(s) on {STRUCTURES[k]}, at least {min_edge_points} needed")
    return Segmentation(str(path), pts)
