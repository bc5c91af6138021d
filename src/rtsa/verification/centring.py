"""Sensitivity of the geometry method to the films' centring difference (beside
Tab. 3-7 of thesis 4.2.12; docs/verification.md "Centring").

The thesis's stated limitation: the glenohumeral joint is not always directly under the X-ray
source, and the pre- and postoperative films are not centred alike. On each drawn demo shoulder
the demo generator (rtsa.demo.generate.generate_geometry, handed in by the workflow script: no stage
imports the demo) writes the shoulder again with point-source films
(``projection: point_source``), the preoperative film centred at the nominal aim and the
postoperative film's joint moved by the grid value (config ``sensitivity.grids.centring``, mm in
the joint's plane) along ``sensitivity.centring_direction`` (image x, y) from it; every other draw
of the shoulder (anatomy, pose, true change, clicks) is the same. The unchanged geometry method
runs on each version and its outputs are compared with that version's ground truth. The
orthographic films of the same shoulder (the thesis's projection model) are the reference row.

Each point-source version is measured three times: with the thesis's method (``parallax`` "none") and
with the parallax correction between the clavicle plane and the joint plane
(:mod:`rtsa.geometry.parallax`, ``parallax`` "corrected": the population clavicle depth
``geometry.parallax.clavicle_depth_mm``, the films' DistanceSourceToDetector, the fitted
magnifications, one refit), and - as the correction's ceiling on the demo, where the true depth is
known - ``parallax`` "true_depth": the same correction at the demo's true mean clavicle depth
(ground truth ``clavicle_mean_depth_mm``; this reads the truth, so it is for the validation only).
The corrected runs reuse the uncorrected fit as their first pass. The orthographic films carry no
source distance; their row is uncorrected only.

This reads the demo's ground truth, so it is a validation (on-demand target ``centring``): the
method itself never sees the truth (only the "true_depth" ceiling uses the true clavicle depth).
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

COMPONENTS = ["cor_medial_mm", "cor_inferior_mm", "prolongation_axial_mm", "prolongation_lateral_mm"]
REFERENCE = "orthographic"
PARALLAX = ["none", "corrected", "true_depth"]  # the thesis's method | corrected at the configured depth | at the demo's true depth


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


def _record(shoulder_id, projection, parallax, offset, res: dict, truth) -> dict:
    rec = {"shoulder_id": shoulder_id, "projection": projection, "parallax": parallax,
           "centring_mm": 0.0 if offset is None else offset, "converged": bool(res["converged"]),
           "flag": "; ".join(res["not_converged"])}
    for c in COMPONENTS:
        m = float(res["results"][c]) if res["results"].get(c) is not None else math.nan
        rec[f"{c}_measured"], rec[f"{c}_true"] = m, float(truth[c])
        rec[f"{c}_error"] = m - float(truth[c])
    return rec


def shoulder_rows(demo_cfg: dict, seed: int, shoulder_id: str, grid, direction, run, *, generate, model_dir,
                  model_file, clavicle_depth_mm: float, workdir=None) -> pd.DataFrame:
    """One row per film version and correction of one shoulder: the orthographic reference, then
    each grid value without the correction ("none"), with it at ``clavicle_depth_mm`` (config
    geometry.parallax.clavicle_depth_mm, "corrected") and, as the correction's ceiling, at the
    demo's true mean clavicle depth ("true_depth": reads the truth, validation only). Measured,
    true and error of every component, whether the fit converged, and for the corrected rows the
    depth used, the factors and the one-iteration residual. ``generate``: the demo geometry
    generator (rtsa.demo.generate.generate_geometry), called as ``generate(cfg, seed, outdir,
    model_dir=, model_file=)``."""
    from rtsa.geometry import films_of, load_shoulder, measure_shoulder, measure_with_parallax
    from rtsa.io import read_tsv
    from rtsa.verification.selection import sheet_row

    rows = []
    cases = [(REFERENCE, None)] + [("point_source", float(v)) for v in grid]
    settings = run.settings()
    with tempfile.TemporaryDirectory(dir=workdir) as tmp:
        for k, (projection, offset) in enumerate(cases):
            out = Path(tmp) / f"v{k}"
            paths = generate(film_cfg(demo_cfg, shoulder_id, offset, direction), seed, out,
                             model_dir=model_dir, model_file=model_file)
            truth = read_tsv(paths["ground_truth"], dtype={"shoulder_id": str}).set_index("shoulder_id").loc[shoulder_id]
            row = sheet_row(paths["sheet"], shoulder_id)
            mesh, pre, post = load_shoulder(row, out, settings, **run.run_kw())
            kw = dict(side=row["side"], glenosphere=row["glenosphere"], settings=settings)
            first = measure_shoulder(mesh, pre, post, **kw)
            rows.append(_record(shoulder_id, projection, "none", offset, first, truth))
            if offset is None:
                continue  # orthographic films: no source distance, nothing to correct
            films = films_of(row, out, {"preop": pre, "postop": post})
            true_depth = float(truth.get("clavicle_mean_depth_mm", math.nan))
            for name, depth in (("corrected", float(clavicle_depth_mm)), ("true_depth", true_depth)):
                if not math.isfinite(depth):
                    continue
                res = measure_with_parallax(mesh, pre, post, films, depth_mm=depth, first=first, **kw)
                par = res["parallax"]
                rec = _record(shoulder_id, projection, name, offset, res, truth)
                rec.update({"clavicle_depth_mm": depth, "clavicle_true_depth_mm": true_depth,
                            "factor_preop": par["preop"]["factor"], "factor_postop": par["postop"]["factor"],
                            "factor_residual_max": max(abs(par[f]["factor_residual"]) for f in ("preop", "postop"))})
                rows.append(rec)
    return pd.DataFrame(rows)


def summary_table(long: pd.DataFrame) -> pd.DataFrame:
    """Per film version (orthographic reference first, then each centring difference without and
    then with the parallax correction): the shoulders, how many converged, and per component the
    mean error and the mean |error| [mm] over the converged shoulders."""
    out = []
    long = with_parallax(long)
    grid = sorted(long.loc[long.projection == "point_source", "centring_mm"].unique())
    keys = [(REFERENCE, "none", 0.0)] + [("point_source", p, v) for p in PARALLAX for v in grid
                                         if ((long.parallax == p) & (long.projection == "point_source")).any()]
    for projection, p, v in keys:
        g = long[(long.projection == projection) & (long.parallax == p) & np.isclose(long.centring_mm, v)]
        ok = g[g.converged]
        rec = {"projection": projection, "parallax": p, "centring_mm": v, "n_shoulders": len(g), "n_converged": len(ok)}
        for c in COMPONENTS:
            e = ok[f"{c}_error"]
            rec[f"{c}_mean_error"] = float(e.mean()) if len(e) else math.nan
            rec[f"{c}_mean_abs_error"] = float(e.abs().mean()) if len(e) else math.nan
        out.append(rec)
    return pd.DataFrame(out)


def with_parallax(long: pd.DataFrame) -> pd.DataFrame:
    """The long table with its ``parallax`` column (a table made before the correction: "none")."""
    if "parallax" in long:
        return long
    return long.assign(parallax="none")


def growth_table(long: pd.DataFrame) -> pd.DataFrame:
    """Per correction (``parallax``) and component: the growth of the error with the centring
    difference [mm of error per mm of centring], the least-squares slope of each shoulder's
    point-source errors over the grid (converged versions only, at least two), as the mean and the
    range over the shoulders."""
    long = with_parallax(long)
    ps = long[(long.projection == "point_source") & long.converged.astype(bool)]
    out = []
    for p in [q for q in PARALLAX if (ps.parallax == q).any()]:
        rec = {"parallax": p}
        for c in COMPONENTS:
            slopes = []
            for _, g in ps[ps.parallax == p].groupby("shoulder_id"):
                x, y = g["centring_mm"].to_numpy(float), g[f"{c}_error"].to_numpy(float)
                ok = np.isfinite(y)
                if ok.sum() >= 2 and np.ptp(x[ok]) > 0:
                    slopes.append(float(np.polyfit(x[ok], y[ok], 1)[0]))
            rec[f"{c}_slope_mean"] = float(np.mean(slopes)) if slopes else math.nan
            rec[f"{c}_slope_min"] = float(np.min(slopes)) if slopes else math.nan
            rec[f"{c}_slope_max"] = float(np.max(slopes)) if slopes else math.nan
        rec["n_shoulders"] = int(ps[ps.parallax == p].shoulder_id.nunique())
        out.append(rec)
    return pd.DataFrame(out)
