"""Rotating the humerus model about its longitudinal axis and the 2D convex hull of each
projection (thesis 4.2.6).

Model frame of the projections (mm): origin at the head centre, ``y`` along the
longitudinal axis towards the distal point, ``x`` the rotating in-plane direction
``cos(theta) e1 + sin(theta) e2``. The head centre and the axis are therefore at the same 2D
place in every view, whatever the rotation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull

from rtsa.geometry.sphere import HumerusAxis


def axis_basis(direction: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Orthonormal (e1, e2, e3) with e3 = direction; e1 is chosen deterministically."""
    e3 = np.asarray(direction, float) / np.linalg.norm(direction)
    ref = np.array([1.0, 0.0, 0.0]) if abs(e3[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = ref - (ref @ e3) * e3
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(e3, e1)
    return e1, e2, e3


def view_angles(increment_deg: float) -> np.ndarray:
    """Angles of a full circle in ``increment_deg`` steps (5 deg -> 72 views)."""
    n = int(round(360.0 / increment_deg))
    if n < 1 or abs(n * increment_deg - 360.0) > 1e-6:
        raise ValueError(f"rotation increment {increment_deg} deg does not divide 360 deg")
    return np.arange(n) * increment_deg


def project(vertices: np.ndarray, axis: HumerusAxis, angle_deg: float) -> np.ndarray:
    """2D projection (n x 2) of ``vertices`` in the model frame at one rotation."""
    e1, e2, e3 = axis_basis(axis.direction)
    v = np.asarray(vertices, float) - axis.sphere.centre
    t = np.deg2rad(angle_deg)
    u = np.cos(t) * e1 + np.sin(t) * e2
    return np.column_stack([v @ u, v @ e3])


@dataclass(frozen=True)
class View:
    angle_deg: float
    hull: np.ndarray  # (k x 2) counter-clockwise convex hull vertices, mm


def view_hulls(vertices: np.ndarray, axis: HumerusAxis, increment_deg: float) -> list[View]:
    """Convex hull of the projection for each rotation of a full circle.

    The projection of the convex hull of the 3D points equals the convex hull of their
    projection, so only the vertices of the 3D hull are projected.
    """
    v = np.asarray(vertices, float)
    cand = v[ConvexHull(v).vertices] if len(v) > 4 else v
    views = []
    for a in view_angles(increment_deg):
        p = project(cand, axis, a)
        h = ConvexHull(p)
        views.append(View(float(a), p[h.vertices]))  # scipy: counter-clockwise in 2D
    return views
