"""Shoulder complex of one shoulder (thesis Fig. 48 / 49), drawn from its geometry.json.

Both states in the common frame (preoperative radiograph at true size): the preoperative and
postoperative clavicle and humerus contours, the fitted model projections, the implant axes,
the three points (preoperative COR, postoperative COR, postoperative position of the
anatomical head centre) and the arrows d_COR, d_H and d_T.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from rtsa.figures.style import new_figure, save

COLOURS = {
    "preop_clavicle": "#1f77b4", "postop_clavicle": "#ff7f0e", "preop_humerus": "#2ca02c",
    "preop_model": "#e377c2", "postop_humerus": "#d62728", "postop_model": "#9467bd",
}
LABELS = {
    "preop_clavicle": "preop clavicle", "postop_clavicle": "postop clavicle", "preop_humerus": "preop humerus",
    "preop_model": "model fitted preop", "postop_humerus": "postop humerus", "postop_model": "model fitted postop",
}


def shoulder_complex(result: Mapping, stem, style: Mapping | None = None):
    """One shoulder's complex, drawn one column wide (the document sets two side by side at print
    size, so its text keeps the column preset's font size), every text at least that size."""
    fig, ax = new_figure(style, 1, 1, width="single_column", aspect=1.3)
    o, p = result["outlines_mm"], result["points_mm"]
    for key in ("preop_clavicle", "postop_clavicle", "preop_humerus", "preop_model", "postop_humerus",
                "postop_model"):
        xy = np.asarray(o[key])
        dashed = key.endswith("model")
        ax.plot(xy[:, 0], xy[:, 1], color=COLOURS[key], lw=0.8, ls="--" if dashed else "-", label=LABELS[key])
    for key, colour in (("component_axis", "#8c564b"), ("anchor_axis", "#7f7f7f")):
        if o.get(key):
            pt, d = np.asarray(o[key][0]), np.asarray(o[key][1])
            seg = np.vstack([pt - 40 * d, pt + 40 * d])
            ax.plot(seg[:, 0], seg[:, 1], color=colour, lw=0.6, ls=":")
    g, b, r = (np.asarray(p[k]) for k in ("cor_preop", "cor_postop", "head_centre_postop"))
    ax.plot(*g, "o", color="#2ca02c", ms=4, label="preop COR")
    ax.plot(*b, "o", color="#1f77b4", ms=4, label="postop COR")
    ax.plot(*r, "o", color="#d62728", ms=4, label="preop COR in postop state")
    for start, end, colour, name in ((g, b, "#1f77b4", "d_COR"), (b, r, "#d62728", "d_H"), (g, r, "#2ca02c", "d_T")):
        ax.annotate("", xy=end, xytext=start, arrowprops={"arrowstyle": "->", "color": colour, "lw": 1.2})
        # the name beside the arrow's middle, off the arrow (perpendicular to it, away from the
        # triangle's centre), on a light box so the three names never print over each other
        mid, centre = 0.5 * (start + end), (g + b + r) / 3.0
        d = end - start
        n = np.array([-d[1], d[0]]) / (np.hypot(*d) or 1.0)
        if np.dot(n, mid - centre) < 0:
            n = -n
        ax.annotate(name, xy=mid, xytext=tuple(10 * n), textcoords="offset points", ha="center", va="center",
                    color=colour, fontsize="small", bbox={"boxstyle": "round,pad=0.1", "fc": "white", "ec": "none",
                                                           "alpha": 0.8})
    res = result["results"]
    title = (f"{result.get('shoulder_id', '')} ({result['side']}, {result['glenosphere']}): "
             f"COR {res['cor_medial_mm']:.1f} mm medial, {res['cor_inferior_mm']:.1f} mm inferior;\n"
             f"d_H {res['prolongation_axial_mm']:.1f} mm axial, {res['prolongation_lateral_mm']:.1f} mm lateral")
    excluded = not result.get("converged", True)
    if excluded:  # the cohort leaves it out (results/geometry/exclusions.tsv): its numbers are not results
        why = "; ".join(result.get("not_converged_detail") or result.get("not_converged") or [])
        title = f"EXCLUDED, fit did not converge ({why}) - not a result:\n{title}"
    ax.set_title(title, fontsize="medium", color="#b00000" if excluded else "black")
    ax.set_aspect("equal")
    ax.set_xlabel("x, to the image's right [mm]")
    ax.set_ylabel("y, superior [mm]")
    # the legend below the axes, off the data, two columns within the column's width
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncol=2, fontsize="small", frameon=False,
               handlelength=1.5, columnspacing=1.0)
    return save(fig, stem, style)


def gallery(results: Sequence[str | Path], stem: str, style: Mapping | None = None) -> dict[str, list[Path]]:
    """The shoulder complex of every shoulder, one after the other in one process: ``results`` are
    geometry.json paths (``<dir>/<shoulder>/geometry.json``), ``stem`` the file stem with a
    ``{shoulder}`` field. Each figure is drawn afresh (``new_figure``), as in a job of its own.
    Returns the files written per shoulder, in the order given."""
    from rtsa.io import read_json

    written = {}
    for path in results:
        sid = Path(path).parent.name
        written[sid] = shoulder_complex(read_json(path), stem.format(shoulder=sid), style)
    return written
