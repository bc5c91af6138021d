"""Monte Carlo draws of one shoulder's geometry: perturbed segmentations, warm-started refits.

Each draw moves every clicked point by the annotation noise (:mod:`rtsa.uncertainty.noise`):
the humerus and clavicle outline points along their local normal, the implant-edge points
perpendicular to their edge, and refits the shoulder with the method of the geometry stage
(:func:`rtsa.geometry.shoulder.measure_shoulder`), warm-started from the shoulder's own solution
(its geometry.json): the preoperative views are a window of ``view_steps`` views either side of
the default preoperative view, the magnification scan a window of ``magnification_steps`` steps
either side of the default preoperative magnification, the clavicle scan a window of
``clavicle_steps`` steps either side of the default ratio (then refined as configured); the
postoperative views stay within the configured window of the preoperative one. Within the
windows the search is the geometry stage's (:func:`rtsa.geometry.fitting.scan_humerus`, same
settings), and the refit is :func:`rtsa.geometry.shoulder.measure_shoulder` itself, given the
humerus model (built once per shoulder) and the window of preoperative views.

Why a view window: the humerus's projections at views some 60-90 deg apart can have nearly the
same hull, so a global search may hop between two such views from one draw to the next (or on
the unperturbed input, when its coarse pass runs at another magnification). The window keeps each
draw near the shoulder's own solution: the intervals describe the annotation noise around it,
not that ambiguity of the view (docs/uncertainty.md).

With ``jitter`` the magnification window's grid is shifted per draw by a uniform phase of
+-half a step, so the grid's quantisation enters the spread instead of pinning every draw to the
default's grid value. Without perturbation and jitter the refit returns the default solution
(:func:`warm_start_check`; tests/test_uncertainty.py).
"""

from __future__ import annotations

import dataclasses
import time
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rtsa.errors import InputDataError
from rtsa.geometry import (OUTPUT_COLUMNS, GeometrySettings, RadiographInput, ct_series_of, humerus_model, load_humerus,
                           load_radiograph, magnification_values, measure_shoulder, radiograph_kwargs)
from rtsa.uncertainty.noise import perturb_contour, perturb_edge


@dataclass(frozen=True)
class Noise:
    contour_mm: float  # SD normal to the humerus / clavicle outline, true size [mm]
    edge_mm: float  # SD of an implant-edge click perpendicular to its edge, image mm [mm]


@dataclass(frozen=True)
class Window:
    view_steps: int  # +- views (geometry.rotation_increment_deg) around the default preoperative view
    magnification_steps: int  # +- steps of geometry.magnification_step_pct around the default M_pre
    clavicle_steps: int  # +- steps of geometry.clavicle_ratio_step around the default ratio
    jitter: bool  # shift the magnification grid per draw by U(-step/2, step/2)


def warm_settings(s: GeometrySettings, default: dict, window: Window, phase_pct: float = 0.0) -> GeometrySettings:
    """The settings of a warm-started refit: scans restricted to windows around the default
    solution (``default``: the shoulder's geometry.json), the magnification grid shifted by
    ``phase_pct``; values outside the configured ranges are dropped."""
    kw = {}
    if s.fixed_magnification_pct is None:
        lo, hi = s.magnification_range_pct
        step, k = s.magnification_step_pct, window.magnification_steps
        m0 = float(default["preop_fit"]["magnification_pct"])
        vals = m0 + phase_pct + step * np.arange(-k, k + 1) if step > 0 else np.array([m0])
        vals = vals[(vals >= lo - 1e-9) & (vals <= hi + 1e-9)]
        if not len(vals):
            vals = np.array([min(max(m0 + phase_pct, lo), hi)])
        kw["magnification_range_pct"] = (float(vals[0]), float(vals[-1]))
    if s.fixed_clavicle_ratio is None:
        grid = magnification_values(*s.clavicle_ratio_range, s.clavicle_ratio_step)
        r0 = float(default["clavicle_fit"]["mutual_magnification"])
        j = int(np.argmin(np.abs(grid - r0)))
        sel = grid[max(0, j - window.clavicle_steps): j + window.clavicle_steps + 1]
        kw["clavicle_ratio_range"] = (float(sel[0]), float(sel[-1]))
    return dataclasses.replace(s, **kw)


def view_window(model, default: dict, steps: int) -> list[int]:
    """Indices of the preoperative views within ``steps`` views of the default one."""
    n = len(model.angles)
    v0 = int(default["preop_fit"]["view_index"])
    return sorted({(v0 + k) % n for k in range(-steps, steps + 1)})


def refit(model, pre: RadiographInput, post: RadiographInput, *, side: str, glenosphere: str,
          settings: GeometrySettings, views: list[int]) -> dict:
    """The method on one (perturbed) segmentation with the preoperative views restricted to
    ``views``: :func:`rtsa.geometry.shoulder.measure_shoulder` with the prebuilt humerus
    ``model`` and ``preop_views``; returns its ``results``, fits and convergence."""
    res = measure_shoulder(None, pre, post, side=side, glenosphere=glenosphere, settings=settings, model=model,
                           preop_views=views)
    return {k: res[k] for k in ("results", "converged", "preop_fit", "postop_fit", "clavicle_fit")}


def perturbed(r: RadiographInput, noise: Noise, magnification_pct: float, rng: np.random.Generator) -> RadiographInput:
    """One draw of a radiograph's segmentation. The contour SD is true size, so on the image it
    is ``contour_mm * (1 + M/100)`` with the radiograph's fitted magnification M."""
    sd = noise.contour_mm * (1.0 + magnification_pct / 100.0)
    edges = {}
    for name in ("component_edges", "anchor_edges"):
        e = getattr(r, name)
        edges[name] = None if e is None else tuple(perturb_edge(p, noise.edge_mm, rng) for p in e)
    return dataclasses.replace(r, humerus=perturb_contour(r.humerus, sd, rng),
                               clavicle=perturb_contour(r.clavicle, sd, rng), **edges)


def _fit_row(res: dict) -> dict:
    """What a draw table keeps of one fit: the outputs and the chosen grid values."""
    return {**{c: float(res["results"][c]) for c in OUTPUT_COLUMNS},
            "converged": bool(res["converged"]),
            "view_preop_deg": res["preop_fit"]["view_angle_deg"],
            "view_postop_deg": res["postop_fit"]["view_angle_deg"],
            "magnification_preop_pct": res["preop_fit"]["magnification_pct"],
            "magnification_postop_pct": res["postop_fit"]["magnification_pct"],
            "clavicle_ratio": res["clavicle_fit"]["mutual_magnification"],
            "iou_preop": res["preop_fit"]["iou"], "iou_postop": res["postop_fit"]["iou"],
            "iou_clavicle": res["clavicle_fit"]["iou"]}


def warm_start_check(refit: dict, default: dict) -> dict:
    """How far a refit of the unperturbed input lies from the default solution: the same views,
    magnification and ratio, and the largest output difference [mm]."""
    a, b = _fit_row(refit), _fit_row(default)
    return {"same_views": a["view_preop_deg"] == b["view_preop_deg"] and a["view_postop_deg"] == b["view_postop_deg"],
            "magnification_preop_diff_pct": abs(a["magnification_preop_pct"] - b["magnification_preop_pct"]),
            "clavicle_ratio_diff": abs(a["clavicle_ratio"] - b["clavicle_ratio"]),
            "max_output_diff_mm": max(abs(a[c] - b[c]) for c in OUTPUT_COLUMNS)}


def shoulder_seed(seed: int, shoulder_id: str) -> list[int]:
    """The shoulder's random stream: the configured seed and a stable hash of its id, so each
    shoulder's draws are the same whichever other shoulders run."""
    return [int(seed), zlib.crc32(str(shoulder_id).encode())]


def interval_table(draws: list[dict], components, level: float) -> dict:
    """Percentile interval (level), median and SD of each component over the usable draws."""
    use = [d for d in draws if d.get("ok") and d.get("converged")]
    q = (1.0 - level) / 2.0
    out = {}
    for c in components:
        v = np.array([d[c] for d in use], float)
        out[c] = ({"lo": float(np.quantile(v, q)), "hi": float(np.quantile(v, 1.0 - q)),
                   "median": float(np.median(v)), "sd": float(v.std(ddof=1)) if len(v) > 1 else float("nan")}
                  if len(v) else {"lo": float("nan"), "hi": float("nan"), "median": float("nan"), "sd": float("nan")})
    return out


def run_draws(mesh, pre: RadiographInput, post: RadiographInput, default: dict, *, side: str, glenosphere: str,
              settings: GeometrySettings, noise: Noise, window: Window, draws: int, seed, log=None) -> tuple[dict, list[dict]]:
    """The warm-start check (the unperturbed refit) and ``draws`` perturbed refits of one shoulder."""
    model = humerus_model(mesh, settings)
    views = view_window(model, default, window.view_steps)
    kw = dict(side=side, glenosphere=glenosphere, views=views)
    t0 = time.process_time()
    check = warm_start_check(refit(model, pre, post, settings=warm_settings(settings, default, window), **kw), default)
    check["cpu_s"] = time.process_time() - t0
    rng = np.random.default_rng(seed)
    m_pre = float(default["preop_fit"]["magnification_pct"])
    m_post = float(default["postop_fit"]["magnification_pct"])
    step = settings.magnification_step_pct
    rows = []
    for d in range(1, draws + 1):
        t0 = time.process_time()
        phase = float(rng.uniform(-0.5, 0.5) * step) if window.jitter else 0.0
        row = {"draw": d, "phase_pct": phase}
        try:
            s = warm_settings(settings, default, window, phase)
            res = refit(model, perturbed(pre, noise, m_pre, rng), perturbed(post, noise, m_post, rng), settings=s, **kw)
            row.update(ok=True, reason="", **_fit_row(res))
        except (InputDataError, ValueError) as exc:
            row.update(ok=False, converged=False, reason=str(exc).splitlines()[0])
        row["cpu_s"] = time.process_time() - t0
        rows.append(row)
        if log is not None:
            log.info("draw %d: %s", d, "ok" if row["ok"] else row["reason"])
    return check, rows


def shoulder_uncertainty(row: dict, default: dict, settings: GeometrySettings, *, threshold_hu: float,
                         radiograph_kw: dict, noise: Noise, window: Window, draws: int, seed: int,
                         components, level: float, log=None) -> dict:
    """One shoulder's uncertainty.json: noise, windows, the warm-start check, the draws and the
    interval of each component. ``row``: the checked sheet's row (files, side, glenosphere);
    ``default``: its geometry.json. A shoulder whose default fit did not converge is recorded as
    skipped with the reason (it is not in the cohort either)."""
    sid = row["shoulder_id"]
    out = {"shoulder_id": sid, "level": level, "draws_requested": int(draws), "seed": shoulder_seed(seed, sid),
           "noise": dataclasses.asdict(noise), "window": dataclasses.asdict(window),
           "default": {c: float(default["results"][c]) for c in OUTPUT_COLUMNS}}
    if not default.get("converged"):
        return {**out, "skipped": "the default fit did not converge: " + ", ".join(default.get("not_converged", []))}
    if settings.virtual_surgery:
        raise ValueError("the uncertainty stage refits measured shoulders, not the virtual surgery")
    t0 = time.process_time()
    mesh = load_humerus(Path(row["ct"]), threshold_hu=threshold_hu, n_nodes=settings.mesh_nodes,
                        stl_orientation=settings.stl_orientation, ct_series=ct_series_of(row),
                        surface=settings.surface_level)
    kw = dict(radiograph_kwargs(row, radiograph_kw, settings), min_contour_points=settings.min_contour_points)
    pre = load_radiograph(row["preop_radiograph"], row["preop_segmentation"], postop=False, **kw)
    post = load_radiograph(row["postop_radiograph"], row["postop_segmentation"], postop=True, **kw)
    load_s = time.process_time() - t0
    check, rows = run_draws(mesh, pre, post, default, side=row["side"], glenosphere=row["glenosphere"],
                            settings=settings, noise=noise, window=window, draws=draws,
                            seed=shoulder_seed(seed, sid), log=log)
    usable = [r for r in rows if r["ok"] and r["converged"]]
    return {**out, "skipped": "", "load_cpu_s": load_s, "warm_start": check,
            "draws_usable": len(usable), "draws_failed": [{"draw": r["draw"], "reason": r["reason"] or "not converged"}
                                                            for r in rows if r not in usable],
            "cpu_s_per_draw": float(np.mean([r["cpu_s"] for r in rows])) if rows else float("nan"),
            "intervals": interval_table(rows, components, level), "draws": rows}


__all__ = ["Noise", "Window", "warm_settings", "view_window", "refit", "perturbed", "warm_start_check", "run_draws",
           "shoulder_uncertainty", "interval_table", "shoulder_seed"]
