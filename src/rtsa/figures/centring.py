"""Fig. 111 (beyond the thesis): the geometry method's COR and prolongation errors against the
films' centring difference (results/sensitivity/centring.tsv, rtsa.verification.centring)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from rtsa.figures.style import new_figure, save
from rtsa.verification.centring import COMPONENTS, REFERENCE

TITLES = {"cor_medial_mm": "COR medial", "cor_inferior_mm": "COR inferior",
          "prolongation_axial_mm": "Prolongation axial", "prolongation_lateral_mm": "Prolongation lateral"}


def fig111_centring(long: pd.DataFrame, stem, style=None):
    """One panel per component: each shoulder's error (measured - true) against the centring
    difference of the point-source films (lines), its orthographic films' error at x = 0 (open
    marker), and the mean |error| over the shoulders (black)."""
    if long.empty:
        raise ValueError("centring: empty table")
    fig, axes = new_figure(style, 2, 2, aspect=0.7, sharex=True)
    conv = long["converged"].astype(bool)
    ps = long[(long["projection"] == "point_source") & conv]
    ref = long[(long["projection"] == REFERENCE) & conv]
    for ax, c in zip(np.ravel(axes), COMPONENTS):
        for i, (sid, g) in enumerate(ps.groupby("shoulder_id", sort=True)):
            g = g.sort_values("centring_mm")
            (line,) = ax.plot(g["centring_mm"], g[f"{c}_error"], marker="o", ms=3, lw=1, label=sid)
            r = ref[ref["shoulder_id"] == sid]
            if len(r):
                ax.plot([0.0], [r[f"{c}_error"].iloc[0]], ls="none", marker="s", ms=6, mfc="none",
                        mec=line.get_color())
        if len(ps):
            m = ps.groupby("centring_mm")[f"{c}_error"].apply(lambda e: e.abs().mean())
            ax.plot(m.index, m.values, color="black", lw=1.6, label="mean |error|")
        ax.axhline(0.0, color="#6b6b6b", lw=0.6)
        ax.set_title(TITLES[c])
        ax.set_ylabel("Error [mm]")
    for ax in np.ravel(axes)[2:]:
        ax.set_xlabel("Centring difference postop vs preop film [mm]")
    np.ravel(axes)[0].plot([], [], ls="none", marker="s", mfc="none", mec="#6b6b6b", label="orthographic films")
    np.ravel(axes)[0].legend(loc="best", fontsize="small")
    return save(fig, stem, style)


__all__ = ["fig111_centring"]
