"""Figures of the sensitivity analysis (thesis Fig. 51-55): the long tables of
results/sensitivity/{analysis}.tsv in, figure out.

One line per drawn patient of d_T against the varied setting; a cell whose fit did not converge
is a gap in the line and a cross on the x axis. The thesis's own setting is a red rectangle
(rotation, sphere area, node count: the same value for every patient) or highlighted points
(magnification, ratio: each patient's optimised value, the ``optimised`` rows).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.patches import Rectangle

from rtsa.figures.style import new_figure, save
from rtsa.verification import ANALYSES, VALUE_LABEL

RECTANGLE = {"rotation", "sphere_area", "nodes", "resection"}


def _label_index(label: str) -> int:
    """A -> 0, B -> 1, ..., Z -> 25, AA -> 26 (the draw's patient letters)."""
    n = 0
    for ch in str(label):
        n = n * 26 + (ord(ch.upper()) - 64)
    return max(n - 1, 0)


def sensitivity_figure(long: pd.DataFrame, analysis: str, stem, style=None):
    """Fig. 51-55: d_T per setting value and patient (see module doc)."""
    if analysis not in ANALYSES:
        raise ValueError(f"unknown analysis {analysis!r}")
    if long.empty:
        raise ValueError(f"{analysis}: empty sensitivity table")
    fig, ax = new_figure(style, aspect=0.5)
    grid = long[long["row"] == "grid"]
    labels = list(dict.fromkeys(long["label"]))
    markers = "osD^v<>p*h"
    n_bad_rows = 0
    for lab in labels:
        i = _label_index(lab)  # same colour and marker for a patient in every figure
        d = grid[grid["label"] == lab].sort_values("value")
        y = np.where(d["converged"].astype(bool), d["change_total_mm"], np.nan)
        sid = d["shoulder_id"].iloc[0] if len(d) else ""
        (line,) = ax.plot(d["value"], y, marker=markers[i % len(markers)], ms=3.5, color=f"C{i % 10}",
                          label=f"Patient {lab} ({sid})")
        bad = d[~d["converged"].astype(bool)]
        if len(bad):
            # outside the data: in a strip above the axes at the setting's x, one row per patient so
            # that the crosses do not hide each other (a cross at some d_T would read as a value)
            ax.plot(bad["value"], np.full(len(bad), 1.04 + 0.045 * (i % 6)), ls="none", marker="x", ms=5,
                    color=line.get_color(), clip_on=False, transform=ax.get_xaxis_transform())
            n_bad_rows = max(n_bad_rows, i % 6 + 1)
        opt = long[(long["label"] == lab) & (long["row"] == "optimised")]
        if analysis not in RECTANGLE and len(opt):
            r = opt.iloc[0]
            if r["converged"]:
                ax.plot([r["value"]], [r["change_total_mm"]], ls="none", marker=markers[i % len(markers)], ms=9,
                        mfc="none", mec="#c0504d", mew=1.4)
    if analysis in RECTANGLE:
        dflt = grid.loc[grid["is_default"].astype(bool), "value"].unique()
        if len(dflt):
            v = float(dflt[0])
            vals = np.sort(grid["value"].unique())
            k = int(np.searchsorted(vals, v))
            lo = vals[k - 1] if k > 0 else v
            hi = vals[k + 1] if k + 1 < len(vals) else v
            if analysis == "rotation":  # log axis: a factor either side
                w0, w1 = v / (v / lo) ** 0.35 if lo < v else v / 1.1, v * (hi / v) ** 0.35 if hi > v else v * 1.1
            else:
                w0, w1 = v - 0.35 * (v - lo) if lo < v else v - 1, v + 0.35 * (hi - v) if hi > v else v + 1
            y0, y1 = ax.get_ylim()
            ax.add_patch(Rectangle((w0, y0), w1 - w0, y1 - y0, fill=False, ec="#c0504d", lw=1.2, zorder=5,
                                   label="setting of the method"))
    if analysis == "rotation":
        ax.set_xscale("log")
        vals = np.sort(grid["value"].unique())
        ax.set_xticks(vals)
        ax.set_xticklabels([f"{int(v)}" for v in vals])
        ax.minorticks_off()
    if analysis == "nodes":
        ax.invert_xaxis()
    ax.set_xlabel(VALUE_LABEL[analysis])
    ax.set_ylabel("Total change $d_T$ [mm]")
    if analysis not in RECTANGLE and (long["row"] == "optimised").any():
        ax.plot([], [], ls="none", marker="o", ms=9, mfc="none", mec="#c0504d", mew=1.4,
                label="optimised (setting of the method)")
    if n_bad_rows:
        ax.text(0.0, 1.04 + 0.045 * n_bad_rows, "not converged:", transform=ax.transAxes, fontsize="x-small",
                va="bottom", color="#6b6b6b")
        ax.plot([], [], ls="none", marker="x", color="#6b6b6b", label="not converged (above the axes)")
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncols=3, frameon=False)
    return save(fig, stem, style)


__all__ = ["sensitivity_figure"]
