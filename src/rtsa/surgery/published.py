"""The thesis's published findings of the virtual-RTSA chapter (5.5-5.6, discussion, conclusions)
beside the regenerated values: one row per checkable statement, computed from the stage's
comparison summary, before/after table, safe-zone table, grid table and the anatomical / RTSA
active abduction load tables (Fig. 100). The row, the load text, the judging helpers and the
thesis's reasons are the joint-load chapter's (:mod:`rtsa.msk.published`): both tables read
alike. The judging thresholds are config ``msk.published``, stated in the rows.
"""

from __future__ import annotations

from dataclasses import asdict

import numpy as np
import pandas as pd

from rtsa.msk import (ABDUCTION, ACTIVE, FINDING_COLUMNS, FLEXION, REASON_FLEXION, REASON_QUALITATIVE, SHRUG, Finding,
                      LoadText, agrees, approx, approx_note)
from rtsa.surgery import targets

#: the muscle of the thesis's finding on the deltoid's force after RTSA (Fig. 100: the middle deltoid)
DELTOID = "DeltoideusScapula_M"
REASON_SHRUG = ("Thesis (discussion): the joint load in shrugging is much lower than in abduction and "
                "forward flexion.")


def surgery_rows(*, summary_path, comparison_rtsa_path, safe_zone_path, grid_path, before_path, after_path,
                 body_mass_kg: float, published: dict) -> pd.DataFrame:
    """Rows of the RTSA chapter from comparison_summary.tsv, comparison_rtsa.tsv, safe_zone.tsv,
    grid_load.tsv and the anatomical / RTSA active abduction load tables (Fig. 100)."""
    muscle = DELTOID
    f = LoadText(body_mass_kg)
    rel, negl = published["approx_rel"], published["negligible_pct"]
    S = targets.COMPARISON_SUMMARY.read(summary_path)
    Z = targets.SAFE_ZONE.read(safe_zone_path)
    G = targets.GRID_LOAD.read(grid_path)
    C = targets.COMPARISON.read(comparison_rtsa_path)
    sp, zp, gp, cp = (str(summary_path), str(safe_zone_path), str(grid_path), str(comparison_rtsa_path))
    rows = []

    def s(state, motion, at="mean", col="change_pct"):
        r = S[(S["state"] == state) & (S["motion"] == motion) & (S["mode"] == ACTIVE) & (S["at"] == at)]
        return float(r[col].iat[0]) if len(r) else float("nan")

    ca, cf, cs = s("no_rc", ABDUCTION), s("no_rc", FLEXION), s("no_rc", SHRUG)
    ok = abs(ca) <= negl and abs(cf) <= negl
    rows.append(Finding("surgery", "Removing subscapularis, supraspinatus and the long biceps: negligible effect in abduction "
                    "and flexion", "5.5", f"|change| <= {negl:g} %", f"abduction {ca:+.1f} %, flexion {cf:+.1f} % (mean load)",
                    agrees(ok), "" if ok else "The regenerated change exceeds the threshold in at least one motion.", "",
                    sp, "change_pct (state no_rc, at mean, active)"))
    ok = ca > 0 and cf < 0
    rows.append(Finding("surgery", "Without the three muscles: slight increase in abduction, slight decrease in flexion",
                    "discussion", "abduction +, flexion -", f"abduction {ca:+.1f} %, flexion {cf:+.1f} %", agrees(ok),
                    "" if ok else "The regenerated signs differ.", "", sp, "change_pct (no_rc, mean, active)"))
    shr_after, abd_before = s("no_rc", SHRUG, "peak", "R_after_N"), s("no_rc", ABDUCTION, "peak", "R_before_N")
    ok = cs > negl and shr_after >= (1 - rel) * abd_before
    rows.append(Finding("surgery", "Without the three muscles: notable increase in shrugging, nearly approaching abduction",
                    "5.5", f"change > {negl:g} %, shrug peak ~ abduction peak",
                    f"shrug {cs:+.1f} % (mean); shrug peak {f.n(shr_after)} vs abduction {f.n(abd_before)}", agrees(ok),
                    "" if ok else (f"The shrug load rises by {cs:.1f} %, its peak is {100 * shr_after / abd_before:.0f} % "
                                   "of the anatomical abduction peak."), REASON_SHRUG if not ok else "", sp,
                    "change_pct, R_after_N, R_before_N (no_rc, active)"))
    ra, rf, rs = s("rtsa", ABDUCTION), s("rtsa", FLEXION), s("rtsa", SHRUG)
    rows.append(Finding("surgery", "After RTSA: slightly lower load in active abduction", "5.5", "change < 0",
                    f"{ra:+.1f} % (mean load)", agrees(ra < 0), "" if ra < 0 else "The regenerated load rises.", "",
                    sp, "change_pct (rtsa, mean, active)"))
    ok = rf > negl
    rows.append(Finding("surgery", "After RTSA: significantly higher load in active forward flexion", "5.5",
                    f"change > {negl:g} %", f"{rf:+.1f} % (mean load)", agrees(ok),
                    "" if ok else f"The regenerated flexion load changes by {rf:+.1f} %, not an increase above {negl:g} %.",
                    REASON_FLEXION if not ok else "", sp, "change_pct (rtsa, mean, active)"))
    shr, abd = s("rtsa", SHRUG, "peak", "R_after_N"), s("rtsa", ABDUCTION, "peak", "R_after_N")
    ok = rs > negl and shr > abd
    rows.append(Finding("surgery", "After RTSA: substantial increase in shrugging, exceeding abduction", "5.5",
                    "shrug increase; shrug > abduction after RTSA",
                    f"shrug {rs:+.1f} % (mean); peaks after RTSA: shrug {f.n(shr)}, abduction {f.n(abd)}", agrees(ok),
                    "" if ok else "After RTSA the regenerated shrug peak is "
                                  f"{'above' if shr > abd else 'below'} abduction's and its mean changes by {rs:+.1f} %.",
                    "", sp, "change_pct, R_after_N (rtsa, active)"))
    c = C[(C["motion"] == FLEXION) & (C["mode"] == ACTIVE)]
    ratios = {k: float(c[f"{k}_N_after"].abs().max() / c[f"{k}_N_before"].abs().max()) for k in ("Rx", "Ry", "Rz")}
    ok = all(v > 2 for v in ratios.values())
    rows.append(Finding("surgery", "After RTSA in flexion all components of the reaction more than double", "5.5",
                    "peak |Rx|, |Ry|, |Rz| after / before > 2",
                    ", ".join(f"{k} x{v:.2f}" for k, v in ratios.items()), agrees(ok),
                    "" if ok else "Not every component's peak doubles.", "", cp,
                    "Rx_N_*, Ry_N_*, Rz_N_* (flexion, active)"))
    b, a = targets.LOAD.read(before_path), targets.LOAD.read(after_path)
    m = b[["x", f"F:{muscle}"]].merge(a[["x", f"F:{muscle}"]], on="x", suffixes=("_before", "_after"))
    ratio = float(m[f"F:{muscle}_after"].mean() / m[f"F:{muscle}_before"].mean())
    ok = approx(ratio, 0.5, rel)
    rows.append(Finding("surgery", "Middle deltoid force about halved after RTSA (active abduction)", "5.5, conclusions",
                    "after / before ~0.5", f"{ratio:.2f} (mean {m[f'F:{muscle}_after'].mean():.0f} N vs "
                    f"{m[f'F:{muscle}_before'].mean():.0f} N)", agrees(ok),
                    "" if ok else f"The regenerated middle deltoid force is {100 * ratio:.0f} % of the anatomical.", "",
                    f"{before_path}; {after_path}", f"F:{muscle} (mean over common frames)"))

    # safe zone (active)
    def z(motion, angle, col):
        r = Z[(Z["motion"] == motion) & (Z["angle_deg"] == angle) & (Z["mode"] == ACTIVE)]
        return float(r[col].iat[0]) if len(r) else float("nan")

    for motion, angle, target, side, section in ((ABDUCTION, 30.0, 25.0, "lateral", "5.6, Fig. 101"),
                                                 (ABDUCTION, 60.0, 35.0, None, "5.6, Fig. 102"),
                                                 (ABDUCTION, 90.0, 25.0, "medial", "5.6, Fig. 103"),
                                                 (FLEXION, 30.0, 30.0, None, "5.6, Fig. 104"),
                                                 (FLEXION, 60.0, 10.0, "lateral", "5.6, Fig. 105")):
        v, best = z(motion, angle, "largest_prolongation_lat0_mm"), z(motion, angle, "best_lateral_mm")
        ok = approx(v, target, rel)
        pub = f"~{target:.0f} mm"
        reg = f"{v:.1f} mm at lateralisation 0" if np.isfinite(v) else "no safe prolongation at lateralisation 0"
        note = "" if ok else approx_note(v, target, "largest safe prolongation", "mm")
        if side:
            good = best > 0 if side == "lateral" else best < 0
            pub += f", {side}isation more favourable"
            reg += f"; the best lateralisation is {best:+.0f} mm"
            if not good:
                note += f" The most favourable lateral shift is {best:+.0f} mm, not {side}."
            ok = bool(ok) and bool(good)
        rows.append(Finding("surgery", f"Safe zone at {angle:.0f} deg of {motion}", section, pub, reg, agrees(ok), note.strip(),
                        "", zp, "largest_prolongation_lat0_mm, best_lateral_mm (active)"))
    sf = z(FLEXION, 90.0, "safe_fraction")
    ok = None if not np.isfinite(sf) else sf == 0
    rows.append(Finding("surgery", "At 90 deg of flexion signs of overloading across the evaluated range", "5.6, Fig. 106",
                    "no grid point below the anatomical load", f"{100 * sf:.0f} % of the grid below the anatomical load",
                    agrees(ok), "" if ok else "Part of the regenerated grid stays below the anatomical load.", "",
                    zp, "safe_fraction (flexion, 90, active)"))
    m30, m60, m90 = (z(ABDUCTION, a_, "max_grid_R_N") for a_ in (30.0, 60.0, 90.0))
    ok = m30 > m60 and m30 > m90
    rows.append(Finding("surgery", "At 30 deg of abduction the highest loads of the three postures", "5.6",
                    "30 deg > 60, 90 deg", f"largest grid load {f.n(m30)}, {f.n(m60)}, {f.n(m90)}", agrees(ok),
                    "" if ok else "The regenerated largest grid load is not highest at 30 deg.", "", zp,
                    "max_grid_R_N (abduction, active)"))
    ref = [z(ABDUCTION, a_, "anatomical_R_N") for a_ in (30.0, 60.0, 90.0)]
    ok = approx(float(np.nanmean(ref)), 800.0, rel)
    rows.append(Finding("surgery", "Anatomical load in abduction (the safe zone's margin) around 800 N", "5.6", "~800 N",
                    ", ".join(f.n(r) for r in ref) + " at 30/60/90 deg", agrees(ok),
                    "" if ok else approx_note(float(np.nanmean(ref)), 800.0, "mean anatomical load at the three postures"),
                    REASON_QUALITATIVE if not ok else "", zp, "anatomical_R_N (abduction, active)"))
    fr = [z(FLEXION, a_, "anatomical_R_N") for a_ in (30.0, 60.0, 90.0)]
    ok = fr[0] < fr[1] < fr[2]
    rows.append(Finding("surgery", "Unlike abduction, the load increases with the angle of forward flexion", "5.6",
                    "30 < 60 < 90 deg", ", ".join(f.n(r) for r in fr), agrees(ok),
                    "" if ok else "The regenerated anatomical flexion load does not increase at every posture.",
                    REASON_FLEXION if not ok else "", zp, "anatomical_R_N (flexion, active)"))
    ok = all(x > y for x, y in zip(fr, ref))
    rows.append(Finding("surgery", "The load in forward flexion is significantly higher than in abduction", "5.6",
                    "flexion > abduction at 30/60/90 deg", ", ".join(f"{x:.0f} vs {y:.0f} N" for x, y in zip(fr, ref)),
                    agrees(ok), "" if ok else "Not higher at every posture.", REASON_FLEXION, zp,
                    "anatomical_R_N (active)"))
    g = G[(G["kind"] == "grid") & (G["mode"] == ACTIVE) & (G["prolongation_axial_mm"] >= 30.0)
          & np.isclose(G["prolongation_lateral_mm"], 0.0)]
    rf_ = G[(G["kind"] == "grid_reference") & (G["mode"] == ACTIVE)]
    mg = g.merge(rf_[["motion", "angle_deg", "R_N"]], on=["motion", "angle_deg"], suffixes=("", "_ref"))
    top = float((mg["R_N"] / mg["R_N_ref"]).max()) if len(mg) else float("nan")
    ok = None if not np.isfinite(top) else top > 3
    rows.append(Finding("surgery", "Prolongation greater than 3 cm could increase the load more than three times",
                    "conclusions", "> 3x the anatomical load", f"up to x{top:.2f} (prolongation >= 30 mm, lateralisation 0)",
                    agrees(ok), "" if ok else "The regenerated increase stays below three times.", "", gp,
                    "R_N (grid and grid_reference, active)"))
    return pd.DataFrame([asdict(r) for r in rows], columns=FINDING_COLUMNS)
