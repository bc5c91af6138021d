"""Edge annotations of the humeral body as an observer exports them from Fiji.

Format (docs/data-formats.md): one CSV per image and observer,
``<annotations_dir>/<image_id>/<observer>.csv``, a Fiji multi-point CSV (:mod:`rtsa.io.fiji`)
whose ``Counter`` is 0 = lateral edge, 1 = medial edge. An ``Edge`` column with the words
lateral/medial may replace ``Counter``. A file with neither is an error naming it: the points
are never assigned to an edge by their order (clicked alternately, a split by order makes two
parallel pseudo-edges and a wrong magnification that passes every check).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from rtsa.errors import InputDataError
from rtsa.io import read_points

EDGE_NAMES = {0: "lateral", 1: "medial"}


@dataclass(frozen=True)
class EdgeAnnotation:
    path: str
    image_id: str
    observer: str
    lateral_px: np.ndarray
    medial_px: np.ndarray


def read_edge_annotation(path: str | Path, min_points: int) -> EdgeAnnotation:
    """Read one annotation CSV, each edge of at least ``min_points`` (config
    magnification.min_points_per_edge); InputDataError names the file and the problem."""
    points = read_points(path, "annotation", require_counter=False)
    path, pts, df = points.path, points.xy, points.table
    if points.counter is not None:
        edge = pd.Series(points.counter).map(EDGE_NAMES)
        if edge.isna().any():
            raise InputDataError(path, "Counter must be 0 (lateral) or 1 (medial)")
    elif "Edge" in df.columns:
        edge = df["Edge"].astype(str).str.strip().str.lower()
        if not edge.isin(["lateral", "medial"]).all():
            raise InputDataError(path, "Edge must be 'lateral' or 'medial'")
    else:
        raise InputDataError(path, "no Counter column (0 = lateral, 1 = medial edge) and no Edge column "
                                   "(lateral/medial): the points cannot be assigned to the edges")
    edge = edge.to_numpy()
    lateral, medial = pts[edge == "lateral"], pts[edge == "medial"]
    for name, side in (("lateral", lateral), ("medial", medial)):
        if len(side) == 0:
            raise InputDataError(path, f"no point on the {name} edge: both parallel edges are needed")
        if len(side) < min_points:
            raise InputDataError(path, f"{len(side)} point(s) on the {name} edge, at least {min_points} needed")
    return EdgeAnnotation(str(path), path.parent.name, path.stem, lateral, medial)


def write_edge_annotation(path: str | Path, lateral_px, medial_px) -> Path:
    """Write points in Fiji's multi-point Measure layout (index, X, Y, Counter)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    lat = np.atleast_2d(lateral_px)
    med = np.atleast_2d(medial_px)
    pts = np.vstack([lat, med])
    df = pd.DataFrame(
        {
            " ": np.arange(1, len(pts) + 1),
            "X": np.round(pts[:, 0], 1),
            "Y": np.round(pts[:, 1], 1),
            "Counter": [0] * len(lat) + [1] * len(med),
        }
    )
    df.to_csv(path, index=False)
    return path


def list_annotations(annotations_dir: str | Path) -> list[Path]:
    """Every ``<image_id>/<observer>.csv`` under the folder, sorted."""
    root = Path(annotations_dir)
    if not root.is_dir():
        raise InputDataError(root, "annotation folder not found")
    return sorted(p for p in root.glob("*/*.csv") if p.is_file())
