"""Figures of the musculoskeletal stage (thesis Fig. 64-68, 82-90): tables in, figure out."""

from __future__ import annotations

import textwrap

import matplotlib
import numpy as np
import pandas as pd
from matplotlib.font_manager import FontProperties

from rtsa.figures.style import legend_below, new_figure, save
from rtsa.msk import ACTIVE, MODE_LINESTYLES, MODEL_COLOURS, MODEL_LABELS, PASSIVE

ELEMENT_COLOURS = {"CE": "#1f77b4", "PEE": "#ff7f0e", "total": "#2ca02c"}
X_LABEL = {
    "shoulder_elv": "GH coordinate shoulder_elv [deg] (not the thesis's elevation angle)",
    "arm_elevation": "Elevation angle: vertical to GH centre-hand line [deg] (thesis 4.3; 90 = arm horizontal)",
    "cor_displacement": "Vertical displacement of the GH centre of rotation [mm]",
}
SHORT_X_LABEL = {"shoulder_elv": "shoulder_elv [deg]", "arm_elevation": "arm elevation [deg]",
                 "cor_displacement": "COR displacement [mm]"}
COMPONENTS = [("R_N", "|R|"), ("Rx_N", "Rx (anterior +)"), ("Ry_N", "Ry (superior +)"),
              ("Rz_N", "Rz (lateral +)")]


def label_muscle_grid(axes, n: int, ncols: int, xlabel: str) -> None:
    """Hide the unused panels of a grid of n muscle panels; force label left, x label at the bottom."""
    for ax in axes[n:]:
        ax.set_visible(False)
    for ax in axes[::ncols]:
        ax.set_ylabel("Force [N]", fontsize="x-small")
    for ax in axes[max(0, n - ncols):n]:
        ax.set_xlabel(xlabel, fontsize="xx-small")


#: a muscle whose force stays below this in a panel carries none: its panel shows 0 to 1 N
NO_FORCE_N = 1e-3


def force_axis(ax) -> None:
    """A force panel from 0 N, its numbers without an offset; a muscle without force (every value
    below :data:`NO_FORCE_N`: the solver's 1e-9 N, not a force) drawn as 0 N on a 0-1 N axis
    rather than on an offset scale of nanonewtons."""
    lines = [ln.get_ydata() for ln in ax.get_lines()]
    top = max((float(np.nanmax(np.abs(y))) for y in lines if len(y)), default=0.0)
    if top < NO_FORCE_N:
        for ln in ax.get_lines():
            ln.set_ydata(np.zeros_like(np.asarray(ln.get_ydata(), float)))
        ax.set_ylim(-0.05, 1.0)
    else:
        lo, hi = ax.get_ylim()
        ax.set_ylim(min(0.0, lo), hi)
    ax.ticklabel_format(axis="y", useOffset=False, style="plain")


def shared_xlabel(fig, text: str) -> None:
    """One x label under a grid whose columns share the x axis, in the axes labels' size and
    wrapped to the figure's width (the long labels of X_LABEL, one per bottom panel, ran into each
    other and past the figure's edge)."""
    size = FontProperties(size=matplotlib.rcParams["axes.labelsize"]).get_size_in_points()
    per_line = max(20, int(fig.get_figwidth() * 72 / (0.6 * size)))  # DejaVu Sans: about 0.55 em a character
    fig.supxlabel("\n".join(textwrap.wrap(text, per_line)), fontsize=size)


def _curve(curves, model, element):
    d = curves[(curves["model"] == model) & (curves["element"] == element)]
    if d.empty:
        raise KeyError(f"curve table has no {model}/{element}")
    return d


def force_length(curves: pd.DataFrame, model: str, stem, style=None):
    """Fig. 64-67: CE (100 % activation), PEE and total force over l_CE / l_CE_opt."""
    fig, ax = new_figure(style, aspect=0.5)
    for el, label in (("CE", "CE"), ("PEE", "PEE"), ("total", "total (CE + PEE)")):
        d = _curve(curves, model, el)
        ax.plot(d["x"], d["force_N"], color=ELEMENT_COLOURS[el], label=label)
    muscle = curves["muscle"].iat[0]
    top = _curve(curves, model, "CE")["force_N"].max()
    ax.set_ylim(0, 2.0 * top)
    ax.set_xlabel("Normalised fibre length l_CE / l_CE,opt [-]")
    ax.set_ylabel("Force [N]")
    ax.set_title(f"{MODEL_LABELS.get(model, model)}: {muscle}, 100 % activation")
    ax.legend(loc="upper left")
    return save(fig, stem, style)


def tendon_curves(curves: pd.DataFrame, stem, style=None):
    """Fig. 68: SEE force over tendon strain for all models."""
    fig, ax = new_figure(style, aspect=0.5)
    models = list(dict.fromkeys(curves["model"]))
    for i, m in enumerate(models):
        d = _curve(curves, m, "SEE")
        ax.plot(d["x"] * 100.0, d["force_N"], color=MODEL_COLOURS.get(m), label=MODEL_LABELS.get(m, m),
                linestyle=["-", "--", "-.", ":"][i % 4])
    ax.set_xlabel("Tendon strain (l_SEE - l_SEE,slack) / l_SEE,slack [%]")
    ax.set_ylabel("Force [N]")
    ax.set_title(f"Serial elastic element: {curves['muscle'].iat[0]}")
    ax.legend(loc="upper left")
    return save(fig, stem, style)


def _xcol(table, x_axis):
    return {"shoulder_elv": "shoulder_elv_deg", "arm_elevation": "arm_elevation_deg",
            "cor_displacement": "cor_displacement_mm"}[x_axis]


RESERVE_PANELS = [("reserve_norm_Nm", "reserve torque |tau_res| [N m]"),
                  ("reserve_fraction", "reserve / gravity torque [-]")]


#: a model whose peak load exceeds this multiple of the lowest model's peak is drawn on its own
#: (right) axis in Fig. 82-84, so that it does not flatten the others into the bottom of the panel
OWN_AXIS_RATIO = 3.0


def _not_converged(table):
    return ~table["converged"].astype(bool)


def _flagged(table):
    """Active frames whose reserve torque is above the flag fraction of the gravity torque (a
    passive frame's flag compares its elastic torque with a gravity torque the passive analysis
    does not balance, docs/msk.md: not marked)."""
    if "reserve_flag" not in table or ("mode" in table and table["mode"].iat[0] != ACTIVE):
        return pd.Series(False, index=table.index)
    return table["reserve_flag"].astype(bool)


def _components(axes, table, x_axis, load_axes=None, **kw):
    """The four load components and the two reserve panels of one table; ``load_axes`` (default
    ``axes``) the axes of the four load components. Frames that did not converge are marked x,
    converged frames flagged for their reserve an open circle."""
    x = table[_xcol(table, x_axis)]
    bad, flagged = _not_converged(table), _flagged(table) & ~_not_converged(table)
    cols = [c for c, _ in COMPONENTS] + [c for c, _ in RESERVE_PANELS]
    targets = list(load_axes or axes[:4]) + list(axes[4:])
    for ax, col in zip(targets, cols):
        if col not in table:
            continue
        ax.plot(x, table[col], **kw)
        if flagged.any():
            ax.scatter(x[flagged], table.loc[flagged, col], s=9, marker="o", facecolors="none",
                       edgecolors=kw.get("color"), linewidths=0.5)
        if bad.any():
            ax.scatter(x[bad], table.loc[bad, col], s=10, marker="x", color=kw.get("color"), linewidths=0.7)


def _legend_below(fig, axes) -> None:
    """One legend for the figure, below the panels (off the data), in four columns."""
    legend_below(fig, axes, ncol=4)


def _grid(style, x_axis, title, flag_fraction=None):
    fig, axes = new_figure(style, 3, 2, aspect=1.0, sharex=True)
    axes = axes.ravel()
    for ax, (_, label) in zip(axes, COMPONENTS + RESERVE_PANELS):
        ax.set_title(label, fontsize="small")
        ax.axhline(0, color="0.7", linewidth=0.5)
    if flag_fraction is not None:
        axes[5].axhline(flag_fraction, color="0.3", linewidth=0.6, linestyle=":")
    # the x label on each bottom panel (a figure-wide label and the legend below would overlap)
    for ax in axes[4:]:
        ax.set_xlabel(SHORT_X_LABEL[x_axis])
    for ax in axes[0:4:2]:
        ax.set_ylabel("GH joint force [N]")
    fig.suptitle(title + " (x: not converged; o: active frame with reserve above the flag fraction)", fontsize="small")
    return fig, axes


def load_by_model(tables: list[pd.DataFrame], motion: str, x_axis: str, stem, style=None):
    """Fig. 82-84: |R|, Rx, Ry, Rz against the x axis per muscle model, active (solid) and
    passive (dashed); frames that did not converge are marked with x."""
    trial = tables[0]["trial"].iat[0]
    fig, axes = _grid(style, x_axis, f"{motion.capitalize()} ({trial}): joint load by muscle model")
    # models far above the lowest (Haeufle's, Geyer's thousands of newtons) get the right axis
    peaks = {}
    for t in tables:
        peaks[t["model"].iat[0]] = max(peaks.get(t["model"].iat[0], 0.0), float(t["R_N"].max()))
    low = min(peaks.values()) if peaks else 0.0
    high = {m for m, p in peaks.items() if low > 0 and p > OWN_AXIS_RATIO * low}
    right = None
    if high:
        right = [ax.twinx() for ax in axes[:4]]
        names = ", ".join(MODEL_LABELS.get(m, m) for m in sorted(high))
        for ax in right:
            ax.set_ylabel(f"{names} [N] (right axis)", fontsize="x-small", color="0.35")
            ax.tick_params(labelsize="x-small", colors="0.35")
    for t in tables:
        m, mode = t["model"].iat[0], t["mode"].iat[0]
        side = right if m in high else None
        _components(axes, t, x_axis, load_axes=side, color=MODEL_COLOURS.get(m), linestyle=MODE_LINESTYLES[mode],
                    label=f"{MODEL_LABELS.get(m, m)}, {mode}" + (" (right axis)" if m in high else ""))
    _legend_below(fig, list(axes) + (right or []))
    return save(fig, stem, style)


def load_by_trial(tables: list[pd.DataFrame], motion: str, x_axis: str, stem, style=None):
    """Fig. 88-90: the three trials of a motion (reference model), active and passive."""
    model = tables[0]["model"].iat[0]
    fig, axes = _grid(style, x_axis, f"{motion.capitalize()}: trials, {MODEL_LABELS.get(model, model)}")
    trials = list(dict.fromkeys(t["trial"].iat[0] for t in tables))
    colours = ["#1f4e79", "#c0504d", "#4f8a3c", "#e69f00", "#7f5fa8"]
    for t in tables:
        tr, mode = t["trial"].iat[0], t["mode"].iat[0]
        _components(axes, t, x_axis, color=colours[trials.index(tr) % len(colours)],
                    linestyle=MODE_LINESTYLES[mode], label=f"{tr}, {mode}")
    _legend_below(fig, axes)
    return save(fig, stem, style)


def muscle_forces(tables: list[pd.DataFrame], motion: str, x_axis: str, stem, style=None):
    """Fig. 85-87: force of each muscle path, active against passive (reference model)."""
    by_mode = {t["mode"].iat[0]: t for t in tables}
    act, pas = by_mode[ACTIVE], by_mode[PASSIVE]
    muscles = [c[2:] for c in act.columns if c.startswith("F:")]
    n = len(muscles)
    ncols = 6
    nrows = int(np.ceil(n / ncols))
    fig, axes = new_figure(style, nrows, ncols, aspect=1.1, sharex=True)
    axes = np.atleast_1d(axes).ravel()
    x_a, x_p = act[_xcol(act, x_axis)], pas[_xcol(pas, x_axis)]
    for ax, m in zip(axes, muscles):
        ax.plot(x_a, act[f"F:{m}"], color="#c0504d", label=ACTIVE)
        ax.plot(x_p, pas[f"F:{m}"], color="#1f4e79", linestyle=MODE_LINESTYLES[PASSIVE], label=PASSIVE)
        ax.set_title(m, fontsize="x-small")
        ax.tick_params(labelsize="xx-small")
        force_axis(ax)
    label_muscle_grid(axes, n, ncols, SHORT_X_LABEL[x_axis])
    model = act["model"].iat[0]
    fig.suptitle(f"{motion.capitalize()} ({act['trial'].iat[0]}): muscle forces, "
                 f"{MODEL_LABELS.get(model, model)}")
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center", ncol=2, fontsize="x-small",
               frameon=False)
    return save(fig, stem, style)
