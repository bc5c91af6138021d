"""Straight lines in the image plane: total-least-squares fit and angles (shared by the
magnification study's implant edges and the geometry stage's implant axis)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Line:
    """A 2D line through ``point`` with unit ``direction``."""

    point: np.ndarray
    direction: np.ndarray

    @property
    def normal(self) -> np.ndarray:
        return np.array([-self.direction[1], self.direction[0]])

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Perpendicular (unsigned) distance of each point to the line."""
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        return np.abs((pts - self.point) @ self.normal)


def fit_line(points) -> Line:
    """Total-least-squares line through two or more points (any orientation).

    Raises ValueError for fewer than two distinct points.
    """
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValueError("points must be an (n, 2) array")
    if len(pts) < 2:
        raise ValueError(f"a line needs at least two points, got {len(pts)}")
    centre = pts.mean(axis=0)
    _, s, vt = np.linalg.svd(pts - centre, full_matrices=False)
    if s[0] <= 1e-12:
        raise ValueError("the points of an edge coincide; no line is defined")
    direction = vt[0] / np.linalg.norm(vt[0])
    return Line(point=centre, direction=direction)


def angle_between_deg(a: Line, b: Line) -> float:
    """Acute angle between two lines in degrees."""
    c = abs(float(a.direction @ b.direction))
    return float(np.degrees(np.arccos(min(1.0, c))))
