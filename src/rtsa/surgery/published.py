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
    about = f"agrees when within +-{100 * rel:g} % of the published value"
    rows = []

    def trial(motion, table=S):
        t = table.loc[table["motion"] == motion, "trial"]
        return str(t.iat[0]) if len(t) else "-"

    def over(state, *motions, stat="mean"):
        return (f"{stat} R_N over the raising phase of " + ", ".join(f"{trial(m)} ({m})" for m in motions)
                + f", active: anatomical vs {state}")

    def s(state, motion, at="mean", col="change_pct"):
        r = S[(S["state"] == state) & (S["motion"] == motion) & (S["mode"] == ACTIVE) & (S["at"] == at)]
        return float(r[col].iat[0]) if len(r) else float("nan")

    ca, cf, cs = s("no_rc", ABDUCTION), s("no_rc", FLEXION), s("no_rc", SHRUG)
    ok = abs(ca) <= negl and abs(cf) <= negl
    rows.append(Finding("surgery", "Removing subscapularis, supraspinatus and the long biceps: negligible effect in abduction "
                    "and flexion", "5.5", f"|change| <= {negl:g} %", f"abduction {ca:+.1f} %, flexion {cf:+.1f} % (mean load)",
                    agrees(ok), "" if ok else "The regenerated change exceeds the threshold in at least one motion.", "",
                    sp, "change_pct (state no_rc, at mean, active)", basis=over("no_rc", ABDUCTION, FLEXION),
                    rule=f"agrees when the mean load changes by at most {negl:g} % in both motions"))
    ok = 0 < ca <= negl and -negl <= cf < 0
    rows.append(Finding("surgery", "Without the three muscles: slight increase in abduction, slight decrease in flexion",
                    "discussion", f"abduction +, flexion -, each at most {negl:g} %", f"abduction {ca:+.1f} %, flexion {cf:+.1f} %",
                    agrees(ok), "" if ok else "The regenerated signs or sizes differ.", "", sp,
                    "change_pct (no_rc, mean, active)", basis=over("no_rc", ABDUCTION, FLEXION),
                    rule=f"agrees when the abduction mean rises and the flexion mean falls, each by at most {negl:g} % "
                         "('slight')"))
    shr_after, abd_before = s("no_rc", SHRUG, "peak", "R_after_N"), s("no_rc", ABDUCTION, "peak", "R_before_N")
    ok = cs > negl and shr_after >= (1 - rel) * abd_before
    rows.append(Finding("surgery", "Without the three muscles: notable increase in shrugging, nearly approaching abduction",
                    "5.5", f"change > {negl:g} %, shrug peak ~ abduction peak",
                    f"shrug {cs:+.1f} % (mean); shrug peak {f.n(shr_after)} vs abduction {f.n(abd_before)}", agrees(ok),
                    "" if ok else (f"The shrug load rises by {cs:.1f} %, its peak is {100 * shr_after / abd_before:.0f} % "
                                   "of the anatomical abduction peak."), REASON_SHRUG if not ok else "", sp,
                    "change_pct, R_after_N, R_before_N (no_rc, active)",
                    basis=over("no_rc", SHRUG) + f"; peak R_N over the raising phase of {trial(SHRUG)} (no_rc) and {trial(ABDUCTION)} "
                          "(anatomical)",
                    rule=f"agrees when the shrug mean rises by more than {negl:g} % and its peak is at least "
                         f"{100 * (1 - rel):g} % of the anatomical abduction peak ('nearly approaching')"))
    ra, rf, rs = s("rtsa", ABDUCTION), s("rtsa", FLEXION), s("rtsa", SHRUG)
    ok = -negl <= ra < 0
    rows.append(Finding("surgery", "After RTSA: slightly lower load in active abduction", "5.5", f"-{negl:g} % <= change < 0",
                    f"{ra:+.1f} % (mean load)", agrees(ok),
                    "" if ok else ("The regenerated load rises." if ra >= 0 else f"The regenerated load falls by more "
                                   f"than {negl:g} %."), "",
                    sp, "change_pct (rtsa, mean, active)", basis=over("rtsa", ABDUCTION),
                    rule=f"agrees when the mean load falls by at most {negl:g} % ('slightly')"))
    ok = rf > negl
    rows.append(Finding("surgery", "After RTSA: significantly higher load in active forward flexion", "5.5",
                    f"change > {negl:g} %", f"{rf:+.1f} % (mean load)", agrees(ok),
                    "" if ok else f"The regenerated flexion load changes by {rf:+.1f} %, not an increase above {negl:g} %.",
                    REASON_FLEXION if not ok else "", sp, "change_pct (rtsa, mean, active)", basis=over("rtsa", FLEXION),
                    rule=f"'significantly' read as a rise of the mean load by more than {negl:g} % (one subject: no "
                         "statistical test)"))
    shr, abd = s("rtsa", SHRUG, "peak", "R_after_N"), s("rtsa", ABDUCTION, "peak", "R_after_N")
    ok = rs > negl and shr > abd
    rows.append(Finding("surgery", "After RTSA: substantial increase in shrugging, exceeding abduction", "5.5",
                    "shrug increase; shrug > abduction after RTSA",
                    f"shrug {rs:+.1f} % (mean); peaks after RTSA: shrug {f.n(shr)}, abduction {f.n(abd)}", agrees(ok),
                    "" if ok else "After RTSA the regenerated shrug peak is "
                                  f"{'above' if shr > abd else 'below'} abduction's and its mean changes by {rs:+.1f} %.",
                    "", sp, "change_pct, R_after_N (rtsa, active)",
                    basis=over("rtsa", SHRUG) + f"; peak R_N after RTSA over the raising phase of {trial(SHRUG)} and {trial(ABDUCTION)}",
                    rule=f"agrees when the shrug mean rises by more than {negl:g} % and its peak after RTSA is above "
                         "abduction's"))
    c = C[(C["motion"] == FLEXION) & (C["mode"] == ACTIVE)]
    ratios = {k: float(c[f"{k}_N_after"].abs().max() / c[f"{k}_N_before"].abs().max()) for k in ("Rx", "Ry", "Rz")}
    ok = all(v > 2 for v in ratios.values())
    rows.append(Finding("surgery", "After RTSA in flexion all components of the reaction more than double", "5.5",
                    "peak |Rx|, |Ry|, |Rz| after / before > 2",
                    ", ".join(f"{k} x{v:.2f}" for k, v in ratios.items()), agrees(ok),
                    "" if ok else "Not every component's peak doubles.", "", cp,
                    "Rx_N_*, Ry_N_*, Rz_N_* (flexion, active)",
                    basis=f"peak |Rx|, |Ry|, |Rz| over the raising phase of {trial(FLEXION)} (flexion, active): anatomical vs rtsa",
                    rule="agrees when every component's peak ratio is above 2"))
    b, a = targets.LOAD.read(before_path), targets.LOAD.read(after_path)
    m = b[["x", f"F:{muscle}"]].merge(a[["x", f"F:{muscle}"]], on="x", suffixes=("_before", "_after"))
    ratio = float(m[f"F:{muscle}_after"].mean() / m[f"F:{muscle}_before"].mean())
    ok = approx(ratio, 0.5, rel)
    rows.append(Finding("surgery", "Middle deltoid force about halved after RTSA (active abduction)", "5.5, conclusions",
                    "after / before ~0.5", f"{ratio:.2f} (mean {m[f'F:{muscle}_after'].mean():.0f} N vs "
                    f"{m[f'F:{muscle}_before'].mean():.0f} N)", agrees(ok),
                    "" if ok else f"The regenerated middle deltoid force is {100 * ratio:.0f} % of the anatomical.", "",
                    f"{before_path}; {after_path}", f"F:{muscle} (mean over common frames)",
                    basis=f"mean middle deltoid force over the frames common to both, {trial(ABDUCTION)} (active): "
                          "anatomical vs rtsa", rule=about))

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
                        "", zp, "largest_prolongation_lat0_mm, best_lateral_mm (active)",
                        basis=f"safe-zone grid at {angle:.0f} deg of {motion}, trial {trial(motion, G)} (active), "
                              "lateralisation 0 and the best lateralisation",
                        rule=about + (f", and the best lateralisation {side}" if side else "")))
    sf = z(FLEXION, 90.0, "safe_fraction")
    ok = None if not np.isfinite(sf) else sf == 0
    rows.append(Finding("surgery", "At 90 deg of flexion signs of overloading across the evaluated range", "5.6, Fig. 106",
                    "no grid point below the anatomical load", f"{100 * sf:.0f} % of the grid below the anatomical load",
                    agrees(ok), "" if ok else "Part of the regenerated grid stays below the anatomical load.", "",
                    zp, "safe_fraction (flexion, 90, active)",
                    basis=f"safe-zone grid at 90 deg of flexion, trial {trial(FLEXION, G)} (active), every grid point",
                    rule="agrees when no grid point is below the anatomical load"))
    m30, m60, m90 = (z(ABDUCTION, a_, "max_grid_R_N") for a_ in (30.0, 60.0, 90.0))
    ok = m30 > m60 and m30 > m90
    rows.append(Finding("surgery", "At 30 deg of abduction the highest loads of the three postures", "5.6",
                    "30 deg > 60, 90 deg", f"largest grid load {f.n(m30)}, {f.n(m60)}, {f.n(m90)}", agrees(ok),
                    "" if ok else "The regenerated largest grid load is not highest at 30 deg.", "", zp,
                    "max_grid_R_N (abduction, active)",
                    basis=f"largest R_N of the safe-zone grid at 30, 60 and 90 deg of abduction, trial {trial(ABDUCTION, G)}",
                    rule="agrees when the largest grid load at 30 deg is above those at 60 and 90 deg"))
    ref = [z(ABDUCTION, a_, "anatomical_R_N") for a_ in (30.0, 60.0, 90.0)]
    ok = approx(float(np.nanmean(ref)), 800.0, rel)
    rows.append(Finding("surgery", "Anatomical load in abduction (the safe zone's margin) around 800 N", "5.6", "~800 N",
                    ", ".join(f.n(r) for r in ref) + " at 30/60/90 deg", agrees(ok),
                    "" if ok else approx_note(float(np.nanmean(ref)), 800.0, "mean anatomical load at the three postures"),
                    REASON_QUALITATIVE if not ok else "", zp, "anatomical_R_N (abduction, active)",
                    basis=f"anatomical R_N at 30, 60 and 90 deg of abduction of one trial, {trial(ABDUCTION, G)} (the "
                          "joint-load chapter's 90 deg value is the mean of the abduction trials), mean of the three",
                    rule=about))
    fr = [z(FLEXION, a_, "anatomical_R_N") for a_ in (30.0, 60.0, 90.0)]
    flexion_rises, abduction_rises = fr[0] < fr[1] < fr[2], ref[0] < ref[1] < ref[2]
    ok = flexion_rises and not abduction_rises
    rows.append(Finding("surgery", "Unlike abduction, the load increases with the angle of forward flexion", "5.6",
                    "flexion 30 < 60 < 90 deg; abduction not", "flexion " + ", ".join(f.n(r) for r in fr)
                    + "; abduction " + ", ".join(f.n(r) for r in ref), agrees(ok),
                    "" if ok else ("The regenerated anatomical flexion load does not increase at every posture."
                                   if not flexion_rises else "The abduction load increases too."),
                    REASON_FLEXION if not ok else "", zp, "anatomical_R_N (flexion, abduction, active)",
                    basis=f"anatomical R_N at 30, 60 and 90 deg, trials {trial(FLEXION, G)} and {trial(ABDUCTION, G)} (active)",
                    rule="agrees when the flexion load rises at every posture and the abduction load does not ('unlike "
                         "abduction')"))
    ok = all(x > y for x, y in zip(fr, ref))
    rows.append(Finding("surgery", "The load in forward flexion is significantly higher than in abduction", "5.6",
                    "flexion > abduction at 30/60/90 deg", ", ".join(f"{x:.0f} vs {y:.0f} N" for x, y in zip(fr, ref)),
                    agrees(ok), "" if ok else "Not higher at every posture.", REASON_FLEXION, zp,
                    "anatomical_R_N (active)",
                    basis=f"anatomical R_N at 30, 60 and 90 deg, trials {trial(FLEXION, G)} and {trial(ABDUCTION, G)} (active)",
                    rule="agrees when flexion is higher at every posture; 'significantly' is not tested (one subject)"))
    g = G[(G["kind"] == "grid") & (G["mode"] == ACTIVE) & (G["prolongation_axial_mm"] >= 30.0)
          & np.isclose(G["prolongation_lateral_mm"], 0.0)]
    rf_ = G[(G["kind"] == "grid_reference") & (G["mode"] == ACTIVE)]
    mg = g.merge(rf_[["motion", "angle_deg", "R_N"]], on=["motion", "angle_deg"], suffixes=("", "_ref"))
    ratio = mg["R_N"] / mg["R_N_ref"]
    top = float(ratio.max()) if len(mg) else float("nan")
    where = mg.loc[ratio.idxmax()] if len(mg) else None
    at = (f" at {where['angle_deg']:.0f} deg of {where['motion']}, prolongation {where['prolongation_axial_mm']:.0f} mm"
          if where is not None else "")
    ok = None if not np.isfinite(top) else top > 3
    rows.append(Finding("surgery", "Prolongation greater than 3 cm could increase the load more than three times",
                    "conclusions", "> 3x the anatomical load", f"up to x{top:.2f}{at} (lateralisation 0)",
                    agrees(ok), "" if ok else "The regenerated increase stays below three times.", "", gp,
                    "R_N (grid and grid_reference, active)",
                    basis="grid R_N / the anatomical reference's at the same posture, every grid posture with "
                          "prolongation >= 30 mm and lateralisation 0 (active)",
                    rule="agrees when the largest ratio is above 3"))
    return pd.DataFrame([asdict(r) for r in rows], columns=FINDING_COLUMNS)
