"""Centre of rotation of the reverse implant on the postoperative radiograph (thesis 4.2.4).

Each cylindrical part (the humeral component's body, the glenosphere's anchor) is clicked on
its two edges; each edge is a total-least-squares line and the part's axis is their midline
(through the mean of the two lines' centres, direction the mean of the two sign-aligned
directions). The COR is the intersection of the two axes; for the 4 mm eccentric glenosphere
the anchor axis is first shifted 4 mm (true size) perpendicular to itself, inferiorly.
"""

from __future__ import annotations

import numpy as np

from rtsa.errors import InputDataError
from rtsa.lines import Line, fit_line


def midline(edge_a: np.ndarray, edge_b: np.ndarray) -> Line:
    la, lb = fit_line(edge_a), fit_line(edge_b)
    db = lb.direction if la.direction @ lb.direction >= 0 else -lb.direction
    d = la.direction + db
    d /= np.linalg.norm(d)
    return Line(0.5 * (la.point + lb.point), d)


def intersect(a: Line, b: Line, *, min_angle_deg: float, path=None) -> np.ndarray:
    """Intersection point of two 2D lines; lines less than ``min_angle_deg`` apart (config
    geometry.min_axis_angle_deg) are an input error."""
    cross = a.direction[0] * b.direction[1] - a.direction[1] * b.direction[0]
    if abs(cross) < np.sin(np.radians(min_angle_deg)):
        ang = np.degrees(np.arcsin(min(1.0, abs(cross))))
        raise InputDataError(path, f"implant edge points give (nearly) parallel axes ({ang:.1f} deg apart, "
                                   f"at least {min_angle_deg} deg needed): no centre of rotation")
    d = b.point - a.point
    t = (d[0] * b.direction[1] - d[1] * b.direction[0]) / cross
    return a.point + t * a.direction


def offset_inferior(line: Line, offset: float) -> Line:
    """The line shifted by ``offset`` perpendicular to itself, towards -y (inferior)."""
    n = np.array([-line.direction[1], line.direction[0]])
    if n[1] > 0:
        n = -n
    return Line(line.point + offset * n, line.direction)
