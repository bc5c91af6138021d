"""Sensitivity of the geometry method to the films' centring difference (issue 11; beside
Tab. 3-7 of thesis 4.2.12; docs/verification.md "Centring").

The thesis's stated limitation: the glenohumeral joint is not always directly under the X-ray
source, and the pre- and postoperative films are not centred alike. On each drawn demo shoulder
the demo generator (rtsa.demo.geometry.generate) writes the shoulder again with point-source films
(``projection: point_source``), the preoperative film centred at the nominal aim and the
postoperative film's joint moved by the grid value (config ``sensitivity.grids.centring``, mm in
the joint's plane) along ``sensitivity.centring_direction`` (image x, y) from it; every other draw
of the shoulder (anatomy, pose, true change, clicks) is the same. The unchanged geometry method
runs on each version and its outputs are compared with that version's ground truth. The
orthographic films of the same shoulder (the thesis's projection model) are the reference row.

This reads the demo's ground truth, so it is a validation (on-demand target ``centring``): the
method itself never sees the truth. Parallax correction is not built.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

COMPONENTS = ["cor_medial_mm", "cor_inferior_mm", "prolongation_axial_mm", "prolongation_lateral_mm"]
REFERENCE = "orthographic"


def film_cfg(demo_cfg: dict, shoulder_id: str, offset_mm: float | None, direction) -> dict:
    """The demo geometry config that writes only ``shoulder_id``: orthographic films
    (``offset_mm`` None) or point-source films with the postoperative joint ``offset_mm`` from the
    preoperative film's centring along ``direction``."""
    cfg = dict(demo_cfg, only_shoulders=[shoulder_id])
    if offset_mm is None:
        return dict(cfg, projection="orthographic", centring_fixed_mm=None)
    d = np.asarray(direction, float)
    if d.shape != (2,) or not np.linalg.norm(d) > 0:
        raise ValueError(f"sensitivity.centring_direction must be a non-zero [x, y], got {direction!r}")
    d = d / np.linalg.norm(d)
    post = (float(offset_mm) * d).tolist()
    return dict(cfg, projection="point_source", centring_fixed_mm=[[0.0, 0.0], post])


def shoulder_rows(demo_cfg: dict, seed: int, shoulder_id: str, grid, direction, run, *, model_dir, model_file,
                  workdir=None) -> pd.DataFrame:
    """One row per film version of one shoulder (the orthographic reference, then each grid
    value): measured, true and error of every component, and whether the fit converged."""
    from rtsa.demo.geometry import generate
    from rtsa.geometry.pipeline import run_shoulder
    from rtsa.io.tables import read_tsv
    from rtsa.verification.selection import sheet_row

    rows = []
    cases = [(REFERENCE, None)] + [("point_source", float(v)) for v in grid]
    with tempfile.TemporaryDirectory(dir=workdir) as tmp:
        for k, (projection, offset) in enumerate(cases):
            out = Path(tmp) / f"v{k}"
            paths = generate(film_cfg(demo_cfg, shoulder_id, offset, direction), seed, out,
                             model_dir=model_dir, model_file=model_file)
            truth = read_tsv(paths["ground_truth"], dtype={"shoulder_id": str}).set_index("shoulder_id").loc[shoulder_id]
            row = sheet_row(paths["sheet"], shoulder_id)
            res, _ = run_shoulder(row, out, run.settings(), **run.run_kw())
            rec = {"shoulder_id": shoulder_id, "projection": projection,
                   "centring_mm": 0.0 if offset is None else offset, "converged": bool(res["converged"]),
                   "flag": "; ".join(res["not_converged"])}
            for c in COMPONENTS:
                m = float(res["results"][c]) if res["results"].get(c) is not None else math.nan
                rec[f"{c}_measured"], rec[f"{c}_true"] = m, float(truth[c])
                rec[f"{c}_error"] = m - float(truth[c])
            rows.append(rec)
    return pd.DataFrame(rows)


def summary_table(long: pd.DataFrame) -> pd.DataFrame:
    """Per film version (orthographic reference first, then each centring difference): the
    shoulders, how many converged, and per component the mean error and the mean |error| [mm]
    over the converged shoulders."""
    out = []
    keys = [(REFERENCE, 0.0)] + [("point_source", v) for v in
                                 sorted(long.loc[long.projection == "point_source", "centring_mm"].unique())]
    for projection, v in keys:
        g = long[(long.projection == projection) & np.isclose(long.centring_mm, v)]
        ok = g[g.converged]
        rec = {"projection": projection, "centring_mm": v, "n_shoulders": len(g), "n_converged": len(ok)}
        for c in COMPONENTS:
            e = ok[f"{c}_error"]
            rec[f"{c}_mean_error"] = float(e.mean()) if len(e) else math.nan
            rec[f"{c}_mean_abs_error"] = float(e.abs().mean()) if len(e) else math.nan
        out.append(rec)
    return pd.DataFrame(out)
