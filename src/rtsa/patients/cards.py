"""One printable page per shoulder (docs/patients.md): who, the shoulder complex, the measured
shifts (with their intervals when the uncertainty target is built), the predicted loads against
the anatomical ones, and the shoulder's point on the safe-zone maps. Standalone HTML (images
embedded), A4, readable at a glance: outside the safe zone is red, inside green."""

from __future__ import annotations

import base64
import html
import io
from pathlib import Path

import numpy as np
import pandas as pd

from rtsa.patients.solve import PARAMETERS

LABELS = {"cor_medial_mm": "COR shift, medial", "cor_inferior_mm": "COR shift, inferior",
          "prolongation_axial_mm": "Humerus prolongation", "prolongation_lateral_mm": "Humerus lateralisation"}
CSS = """
@page { size: A4; margin: 12mm; }
body { font-family: "DejaVu Sans", Arial, sans-serif; font-size: 10pt; color: #222; max-width: 186mm; margin: auto; }
h1 { font-size: 15pt; margin: 0 0 2mm 0; } h2 { font-size: 11pt; margin: 4mm 0 1mm 0; border-bottom: 1px solid #999; }
table { border-collapse: collapse; width: 100%; }
td, th { padding: 1px 5px; text-align: right; border-bottom: 1px solid #ddd; }
th:first-child, td:first-child { text-align: left; }
.out { background: #f8d0c8; font-weight: bold; } .in { background: #d6ecd2; }
.verdict { font-size: 12pt; padding: 2mm; margin: 2mm 0; } .row { display: flex; gap: 4mm; align-items: flex-start; }
.row img { max-width: 100%; } .note { color: #555; font-size: 8pt; }
"""


def _png(fig) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    return base64.b64encode(buf.getvalue()).decode()


def _maps(grid: pd.DataFrame, own: pd.DataFrame, angle: float, mode: str) -> str:
    """The shoulder on the safe-zone map of each motion at ``angle`` (grid at the cohort-mean COR)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    motions = [m for m in own["motion"].unique()]
    fig, axes = plt.subplots(1, len(motions), figsize=(7.2, 2.6), squeeze=False, constrained_layout=True)
    for ax, motion in zip(axes[0], motions):
        sel = (grid["motion"] == motion) & np.isclose(grid["angle_deg"], angle) & (grid["mode"] == mode)
        g = grid[sel & (grid["kind"] == "grid")]
        ref = float(grid.loc[sel & (grid["kind"] == "grid_reference"), "R_N"].mean())
        t = g.groupby(["prolongation_axial_mm", "prolongation_lateral_mm"])["R_N"].mean().unstack(1).sort_index()
        lat, prol, z = t.columns.to_numpy(float), t.index.to_numpy(float), t.to_numpy(float)
        cs = ax.contourf(lat, prol, z, levels=12, cmap="viridis")
        fig.colorbar(cs, ax=ax).set_label("|R| [N]", fontsize=7)
        if np.nanmin(z) < ref < np.nanmax(z):
            ax.contour(lat, prol, z, levels=[ref], colors="white", linewidths=1.5)
        r = own[(own["motion"] == motion) & np.isclose(own["angle_deg"], angle) & (own["mode"] == mode)]
        if len(r):
            r = r.iloc[0]
            ax.plot(r["prolongation_lateral_mm"], r["prolongation_axial_mm"], "o", markersize=9,
                    color="#c0392b" if not r["inside"] else "#27ae60", markeredgecolor="white")
        ax.set_title(f"{motion} {angle:g} deg ({mode})", fontsize=8)
        ax.set_xlabel("lateralisation [mm]", fontsize=7)
        ax.set_ylabel("prolongation [mm]", fontsize=7)
        ax.tick_params(labelsize=6)
    out = _png(fig)
    plt.close(fig)
    return out


def card_html(shoulder: str, cohort_row: pd.Series, own: pd.DataFrame, comparison: pd.DataFrame, grid: pd.DataFrame,
              *, complex_png: Path | None, intervals: pd.Series | None, posture: dict) -> str:
    """The card of one shoulder. ``own``: its rows of the loads table; ``comparison``: its rows of
    the exact-vs-grid table; ``intervals``: its row of the uncertainty cohort table (or None)."""
    mode = posture["mode"]
    act = own[own["mode"] == mode].sort_values(["motion", "angle_deg"])
    n_out = int((~act["inside"]).sum())
    e = html.escape
    who = ", ".join(f"{k} {e(str(cohort_row[c]))}" for k, c in (("patient", "patient_id"), ("sex", "sex"),
                    ("age", "age_years"), ("side", "side"), ("indication", "indication"), ("surgeon", "surgeon"),
                    ("glenosphere", "glenosphere")) if c in cohort_row)
    verdict = (f'<div class="verdict out">Outside the safe zone at {n_out} of {len(act)} postures ({mode})</div>'
               if n_out else f'<div class="verdict in">Inside the safe zone at all {len(act)} postures ({mode})</div>')
    rows = []
    for p in PARAMETERS:
        lo, hi = (intervals.get(f"{p}_lo"), intervals.get(f"{p}_hi")) if intervals is not None else (None, None)
        iv = f"{lo:.1f} to {hi:.1f}" if lo is not None and np.isfinite(lo) else "not built"
        rows.append(f"<tr><td>{LABELS[p]}</td><td>{float(act[p].iat[0]) if len(act) else float('nan'):.1f}</td>"
                    f"<td>{iv}</td></tr>")
    shifts = "<table><tr><th>measured</th><th>mm</th><th>interval</th></tr>" + "".join(rows) + "</table>"
    comp = comparison[comparison["mode"] == mode].set_index(["motion", "angle_deg"])
    lrows = []
    for r in act.itertuples(index=False):
        g = comp["grid_R_N"].get((r.motion, r.angle_deg), float("nan"))
        cls = "in" if r.inside else "out"
        own_n = f"{r.R_N:.0f}" + (f" ({r.R_lo_N:.0f}-{r.R_hi_N:.0f})" if np.isfinite(r.R_lo_N) else "")
        lrows.append(f'<tr class="{cls}"><td>{r.motion} {r.angle_deg:g} deg</td><td>{own_n}</td>'
                     f"<td>{r.R_pct_bw:.0f}</td><td>{r.anatomical_R_N:.0f}</td><td>{r.ratio:.2f}</td>"
                     f"<td>{'inside' if r.inside else 'OUTSIDE'}</td><td>{'' if not np.isfinite(g) else f'{g:.0f}'}</td>"
                     f"<td>{'yes' if r.reserve_flag else ''}</td></tr>")
    loads = ("<table><tr><th>posture</th><th>own RTSA N</th><th>%BW</th><th>anatomical N</th><th>ratio</th>"
             "<th>safe zone</th><th>cohort-mean grid N</th><th>reserve</th></tr>" + "".join(lrows) + "</table>")
    img = (f'<img src="data:image/png;base64,{base64.b64encode(complex_png.read_bytes()).decode()}" '
           f'alt="shoulder complex" style="max-height:62mm">' if complex_png and complex_png.is_file() else "")
    maps = f'<img src="data:image/png;base64,{_maps(grid, own, float(posture["angle_deg"]), mode)}" alt="safe zone">'
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>Shoulder {e(shoulder)}: own virtual RTSA</title>
<style>{CSS}</style></head><body>
<h1>Shoulder {e(shoulder)}: its own virtual RTSA</h1>
<div>{who}</div>
{verdict}
<div class="row"><div style="flex:1">{img}</div><div style="flex:1"><h2>Measured geometry change</h2>{shifts}</div></div>
<h2>Predicted glenohumeral load against the anatomical load</h2>{loads}
<h2>Its point on the safe-zone maps (grid at the cohort-mean COR shift; white line: anatomical load)</h2>{maps}
<p class="note">Generic musculoskeletal model (one scaled subject) with this shoulder's measured COR shift and
humerus displacement; the load is that model's, not a measurement of this patient. Inside: own load at or below
the anatomical load of the same posture.</p>
</body></html>
"""


def write_cards(loads: pd.DataFrame, comparison: pd.DataFrame, grid: pd.DataFrame, cohort: pd.DataFrame, out_dir,
                *, gallery: str, posture: dict, intervals: pd.DataFrame | None = None) -> pd.DataFrame:
    """Every shoulder's card into ``out_dir`` (<shoulder>.html); ``gallery``: the shoulder-complex
    PNGs' pattern (``.../{shoulder}``). Returns the index (shoulder_id, file, n_outside)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    iv = intervals.set_index("shoulder_id") if intervals is not None else None
    cohort = cohort.set_index("shoulder_id")
    rows = []
    for sid, own in loads.groupby("shoulder_id", sort=True):
        text = card_html(sid, cohort.loc[sid], own, comparison[comparison["shoulder_id"] == sid], grid,
                         complex_png=Path(gallery.format(shoulder=sid) + ".png"),
                         intervals=iv.loc[sid] if iv is not None and sid in iv.index else None, posture=posture)
        path = out_dir / f"{sid}.html"
        path.write_text(text)
        act = own[own["mode"] == posture["mode"]]
        rows.append({"shoulder_id": sid, "file": str(path), "n_outside": int((~act["inside"]).sum())})
    return pd.DataFrame(rows, columns=["shoulder_id", "file", "n_outside"])


def links_text(index: pd.DataFrame, relative_to: str) -> str:
    """The cards as reStructuredText links, relative to the document's folder; outside first."""
    import os

    parts = []
    for r in index.sort_values(["n_outside", "shoulder_id"], ascending=[False, True]).itertuples(index=False):
        rel = os.path.relpath(r.file, relative_to)
        mark = f" ({r.n_outside} outside)" if r.n_outside else ""
        parts.append(f"`{r.shoulder_id}{mark} <{rel}>`__")
    return ", ".join(parts) if parts else "no shoulder"
