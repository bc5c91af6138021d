"""Figures of each shoulder's own virtual RTSA (the patients chapter): tables in, figure out."""

from __future__ import annotations

import numpy as np
import pandas as pd

from rtsa.figures.style import new_figure, save

INSIDE, OUTSIDE = "#1f4e79", "#d55e00"


def _grid_table(grid: pd.DataFrame, motion: str, angle: float, mode: str):
    sel = (grid["motion"] == motion) & np.isclose(grid["angle_deg"], angle) & (grid["mode"] == mode)
    g = grid[sel & (grid["kind"] == "grid")]
    ref = float(grid.loc[sel & (grid["kind"] == "grid_reference"), "R_N"].mean())
    table = g.groupby(["prolongation_axial_mm", "prolongation_lateral_mm"])["R_N"].mean().unstack(1).sort_index()
    return table.columns.to_numpy(float), table.index.to_numpy(float), table.to_numpy(float), ref


def patients_on_safe_zone(grid: pd.DataFrame, loads: pd.DataFrame, motion: str, angles, mode: str, levels: int,
                          stem, style=None):
    """The safe-zone maps of one motion (the grid at the cohort-mean COR shift, one panel per
    angle, ``mode``) with every shoulder at its own prolongation and lateralisation, labelled;
    a shoulder whose own load (its own COR shift) is above the anatomical load is highlighted."""
    angles = [float(a) for a in angles]
    fig, axes = new_figure(style, 1, len(angles), aspect=0.42, squeeze=False)
    for ax, angle in zip(axes[0], angles):
        lat, prol, z, ref = _grid_table(grid, motion, angle, mode)
        zmin, zmax = float(np.nanmin(z)), float(np.nanmax(z))
        top = min(zmax, 2.5 * ref) if ref > zmin else zmax
        cs = ax.contourf(lat, prol, z, levels=np.linspace(zmin, top if top > zmin else zmin + 1.0, levels),
                         cmap="viridis", extend="max" if zmax > top else "neither")
        fig.colorbar(cs, ax=ax).set_label("grid |R| [N]", fontsize="x-small")
        if zmin < ref < zmax:
            ax.contour(lat, prol, z, levels=[ref], colors="white", linewidths=1.4)
        p = loads[(loads["motion"] == motion) & np.isclose(loads["angle_deg"], angle) & (loads["mode"] == mode)]
        for inside, colour, size in ((True, INSIDE, 14), (False, OUTSIDE, 30)):
            q = p[p["inside"] == inside]
            ax.scatter(q["prolongation_lateral_mm"], q["prolongation_axial_mm"], s=size, c="white" if inside else colour,
                       edgecolors=colour, linewidths=0.8, zorder=3,
                       label="inside (own load)" if inside else "outside (own load)")
        for r in p.itertuples(index=False):
            ax.annotate(str(r.shoulder_id), (r.prolongation_lateral_mm, r.prolongation_axial_mm), fontsize=4.5,
                        xytext=(2, 2), textcoords="offset points", color=OUTSIDE if not r.inside else "black",
                        fontweight="normal" if r.inside else "bold", zorder=4)
        px, py = p["prolongation_lateral_mm"], p["prolongation_axial_mm"]  # the shoulders beyond the grid too
        ax.set_xlim(min(lat.min(), px.min() - 2), max(lat.max(), px.max() + 2))
        ax.set_ylim(min(prol.min(), py.min() - 2), max(prol.max(), py.max() + 2))
        ax.set_xlabel("Lateralisation [mm]", fontsize="small")
        n_out = int((~p["inside"]).sum())
        ax.set_title(f"{angle:g} deg: {n_out} of {len(p)} outside", fontsize="small")
    axes[0][0].set_ylabel("Humerus prolongation [mm]")
    axes[0][0].legend(loc="lower left", fontsize="xx-small")
    fig.suptitle(f"Each shoulder on the safe zone, {motion} ({mode}); the map at the cohort-mean COR shift")
    return save(fig, stem, style)


def load_ratio_vs_prolongation(loads: pd.DataFrame, motions, mode: str, stem, style=None):
    """Each shoulder's predicted load ratio (own RTSA / anatomical) against its prolongation, one
    panel per motion, one colour per angle; above 1: outside the safe zone."""
    motions = list(motions)
    fig, axes = new_figure(style, 1, len(motions), aspect=0.45, squeeze=False)
    for ax, motion in zip(axes[0], motions):
        p = loads[(loads["motion"] == motion) & (loads["mode"] == mode)]
        for angle, sub in p.groupby("angle_deg", sort=True):
            dots = ax.scatter(sub["prolongation_axial_mm"], sub["ratio"], s=12, label=f"{angle:g} deg", zorder=3)
            out = sub[~sub["inside"]]
            ax.scatter(out["prolongation_axial_mm"], out["ratio"], s=40, facecolors="none",
                       edgecolors=dots.get_facecolor()[0], linewidths=0.8, zorder=3)
        ax.axhline(1.0, color="black", linewidth=0.8, linestyle="--")
        ax.set_xlabel("Humerus prolongation [mm] (measured)")
        ax.set_title(motion, fontsize="small")
    axes[0][0].set_ylabel("|R| own RTSA / anatomical [-]")
    axes[0][0].legend(fontsize="x-small", title="angle", title_fontsize="x-small")
    fig.suptitle(f"Predicted load ratio per shoulder ({mode}); ringed: outside the safe zone")
    return save(fig, stem, style)
