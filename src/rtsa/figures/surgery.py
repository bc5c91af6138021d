"""Figures of the virtual RTSA and the safe zone (thesis Fig. 91-107): tables in, figure out."""

from __future__ import annotations

import numpy as np
import pandas as pd

from rtsa.figures import msk as msk_figs
from rtsa.figures.style import legend_below, new_figure, save
from rtsa.msk import ACTIVE, MODES
from rtsa.msk import X_COLUMN as X_COL

# one vocabulary of axes and components for the joint-load figures of chapters 5.3-5.6
X_LABEL = msk_figs.X_LABEL
SHORT_X = msk_figs.SHORT_X_LABEL
COMPONENTS = msk_figs.COMPONENTS
STATE_LABEL = {"no_rc": "without SSC, SSP, LHB", "rtsa": "after RTSA"}
BEFORE, AFTER = "#1f4e79", "#c0504d"


def _x(comp: pd.DataFrame, x_axis: str, when: str) -> pd.Series:
    return comp[f"{X_COL[x_axis]}_{when}"]


def load_before_after(comp: pd.DataFrame, motion: str, x_axis: str, stem, style=None):
    """Fig. 91-96: |R|, Rx, Ry, Rz against the x axis, anatomical (all muscles) vs the state;
    active analysis. Frames that did not converge are marked x."""
    c = comp[(comp["motion"] == motion) & (comp["mode"] == ACTIVE)].sort_values("x")
    state = c["state"].iat[0]
    fig, axes = new_figure(style, 2, 2, aspect=0.7, sharex=True)
    axes = axes.ravel()
    for ax, (col, label) in zip(axes, COMPONENTS):
        for when, colour, text in (("before", BEFORE, "anatomical, all muscles"),
                                   ("after", AFTER, STATE_LABEL.get(state, state))):
            x, y = _x(c, x_axis, when), c[f"{col}_{when}"]
            ax.plot(x, y, color=colour, linestyle="-" if when == "before" else "--", label=text)
            bad = ~c[f"converged_{when}"].fillna(True).astype(bool)
            if bad.any():
                ax.scatter(x[bad], y[bad], marker="x", s=8, color=colour, linewidths=0.6)
        ax.axhline(0, color="0.7", linewidth=0.5)
        ax.set_title(label)
    msk_figs.shared_xlabel(fig, X_LABEL[x_axis])
    for ax in axes[::2]:
        ax.set_ylabel("GH joint force [N]")
    axes[0].legend(loc="best", fontsize="x-small")
    fig.suptitle(f"{motion.capitalize()} ({c['trial'].iat[0]}), active: {STATE_LABEL.get(state, state)}")
    return save(fig, stem, style)


def components_planes(comp: pd.DataFrame, motion: str, stem, style=None):
    """Fig. 97-99: reaction components after against before, sagittal (Rx-Ry) and frontal
    (Rz-Ry) plane, active analysis; the start of the motion is marked with a circle."""
    c = comp[(comp["motion"] == motion) & (comp["mode"] == ACTIVE)].sort_values("x")
    fig, axes = new_figure(style, 1, 2, aspect=0.45)
    for ax, (hcol, hlabel) in zip(axes, (("Rx_N", "Rx (anterior +) [N]"), ("Rz_N", "Rz (lateral +) [N]"))):
        for when, colour, text in (("before", BEFORE, "anatomical"), ("after", AFTER, "after RTSA")):
            d = c.dropna(subset=[f"{hcol}_{when}", f"Ry_N_{when}"])
            ax.plot(d[f"{hcol}_{when}"], d[f"Ry_N_{when}"], color=colour, label=text)
            if len(d):
                ax.plot(d[f"{hcol}_{when}"].iat[0], d[f"Ry_N_{when}"].iat[0], "o", color=colour, markersize=4,
                        markerfacecolor="white", label=f"start ({text})")
        ax.axhline(0, color="0.7", linewidth=0.5)
        ax.axvline(0, color="0.7", linewidth=0.5)
        ax.set_xlabel(hlabel)
        ax.set_ylabel("Ry (superior +) [N]")
        ax.set_aspect("equal", adjustable="datalim")
    axes[0].set_title("Sagittal plane")
    axes[1].set_title("Frontal plane")
    axes[1].legend(loc="best", fontsize="x-small")
    fig.suptitle(f"{motion.capitalize()} ({c['trial'].iat[0]}), active: GH reaction before and after RTSA")
    return save(fig, stem, style)


def _muscle_grid(tables: list[tuple[pd.DataFrame, str, str, str]], x_axis: str, title: str, stem, style=None):
    """Small multiples: one panel per muscle, one line per (table, label, colour, linestyle)."""
    muscles = list(dict.fromkeys(c[2:] for t, *_ in tables for c in t.columns if c.startswith("F:")))
    n, ncols = len(muscles), 6
    nrows = int(np.ceil(n / ncols))
    fig, axes = new_figure(style, nrows, ncols, aspect=1.1, sharex=True)
    axes = np.atleast_1d(axes).ravel()
    for ax, m in zip(axes, muscles):
        for t, label, colour, ls in tables:
            if f"F:{m}" in t:
                ax.plot(t[X_COL[x_axis]], t[f"F:{m}"], color=colour, linestyle=ls, label=label)
        ax.set_title(m, fontsize="x-small")
        ax.tick_params(labelsize="xx-small")
        msk_figs.force_axis(ax)
    msk_figs.label_muscle_grid(axes, n, ncols, SHORT_X[x_axis])
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=len(labels), fontsize="x-small")
    fig.suptitle(title)
    return save(fig, stem, style)


def muscle_forces_before_after(before: pd.DataFrame, after: pd.DataFrame, x_axis: str, stem, style=None):
    """Fig. 100: force of each muscle path in active abduction, anatomical vs after RTSA
    (muscles removed by the RTSA have the anatomical line only)."""
    return _muscle_grid([(before, "anatomical", BEFORE, "-"), (after, "after RTSA", AFTER, "--")], x_axis,
                        f"Active abduction ({before['trial'].iat[0]}, {before['model'].iat[0]}): muscle forces "
                        "before and after RTSA", stem, style)


def muscle_forces_prolongations(a: pd.DataFrame, b: pd.DataFrame, states: pd.DataFrame, x_axis: str, stem,
                                style=None):
    """Fig. 107: force of each muscle path in active abduction for two prolongations (COR at the
    RTSA position, three muscles removed)."""
    st = states.set_index("state")
    lab = {}
    for name in ("fig107_a", "fig107_b"):
        r = st.loc[name]
        lab[name] = f"prolongation {r['prolongation_axial_mm']:.1f} mm, lateral {r['prolongation_lateral_mm']:.1f} mm"
    return _muscle_grid([(a, lab["fig107_a"], BEFORE, "-"), (b, lab["fig107_b"], AFTER, "--")], x_axis,
                        f"Active abduction ({a['trial'].iat[0]}, {a['model'].iat[0]}): muscle forces for two "
                        "humerus prolongations", stem, style)


def safe_zone_map(grid: pd.DataFrame, states: pd.DataFrame, motion: str, angle: float, levels: int, stem,
                  style=None):
    """Fig. 101-106: GH load over lateralisation (x) and prolongation (y) at one angle of one
    motion, active and passive panels; the thick line is the anatomical load at that angle (the
    safe-zone boundary; hatched: above it), the cross the cohort-mean RTSA. The colours of a mode
    span the whole grid of the motion (every angle), on round levels, so the figures of one motion
    share one scale; grid points that did not converge are marked x, active points flagged for
    their reserve a small open circle."""
    from matplotlib.ticker import MaxNLocator

    fig, axes = new_figure(style, 1, 2, aspect=0.45)
    rt = states.set_index("state").loc["rtsa"]
    for ax, mode in zip(axes, MODES):
        of_motion = (grid["motion"] == motion) & (grid["mode"] == mode) & (grid["kind"] == "grid")
        sel = (grid["motion"] == motion) & np.isclose(grid["angle_deg"], angle) & (grid["mode"] == mode)
        g = grid[sel & (grid["kind"] == "grid")]
        ref = float(grid.loc[sel & (grid["kind"] == "grid_reference"), "R_N"].mean())
        table = g.groupby(["prolongation_axial_mm", "prolongation_lateral_mm"])["R_N"].mean().unstack(1).sort_index()
        lat, prol, z = table.columns.to_numpy(float), table.index.to_numpy(float), table.to_numpy(float)
        # one scale per motion and mode: the motion's whole grid, on round levels
        zall = grid.loc[of_motion, "R_N"].to_numpy(float)
        lo, hi = float(np.nanmin(zall)), float(np.nanmax(zall))
        lv = MaxNLocator(nbins=max(2, 2 * levels), steps=[1, 2, 2.5, 5, 10]).tick_values(lo, hi if hi > lo else lo + 1.0)
        lv = lv[(lv >= lo - (lv[1] - lv[0])) & (lv <= hi + (lv[1] - lv[0]))]
        cs = ax.contourf(lat, prol, z, levels=lv, cmap="viridis")
        cb = fig.colorbar(cs, ax=ax, ticks=MaxNLocator(nbins=6, steps=[1, 2, 2.5, 5, 10]))
        cb.set_label("GH joint force |R| [N]")
        if np.nanmin(z) < ref < np.nanmax(z):
            ax.contour(lat, prol, z, levels=[ref], colors="white", linewidths=1.6)
            ax.contourf(lat, prol, z, levels=[ref, np.nanmax(z) + 1.0], colors="none", hatches=["///"])
        if "converged" in g and (~g["converged"].astype(bool)).any():
            bad = g[~g["converged"].astype(bool)]
            ax.plot(bad["prolongation_lateral_mm"], bad["prolongation_axial_mm"], "x", color="black", markersize=4,
                    linestyle="none", label="not converged")
        flagged = (g[g["reserve_flag"].astype(bool) & g["converged"].astype(bool)]
                   if mode == ACTIVE and "reserve_flag" in g else g.iloc[:0])
        if len(flagged):
            ax.plot(flagged["prolongation_lateral_mm"], flagged["prolongation_axial_mm"], "o", markersize=3,
                    markerfacecolor="none", markeredgecolor="orange", linestyle="none",
                    label="reserve above the flag fraction")
        ax.plot(float(rt["prolongation_lateral_mm"]), float(rt["prolongation_axial_mm"]), "x", color="red",
                markersize=6, label="cohort-mean RTSA")
        ax.set_xlabel("Lateralisation of the humerus [mm] (negative = medial)")
        ax.set_ylabel("Humerus prolongation [mm]")
        where = "inside" if np.nanmin(z) < ref < np.nanmax(z) else ("all below" if np.nanmax(z) <= ref else "all above")
        ax.set_title(f"{mode}: anatomical {ref:.0f} N ({where})", fontsize="small")
    legend_below(fig, axes)
    x_used = grid.loc[(grid["motion"] == motion) & np.isclose(grid["angle_deg"], angle), "x"].mean()
    fig.suptitle(f"Safe zone, {motion} at {angle:g} deg (frame at {x_used:.1f} deg), COR at the RTSA position")
    return save(fig, stem, style)
