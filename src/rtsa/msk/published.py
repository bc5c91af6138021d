"""The thesis's published findings (5.3-5.4, discussion) beside the regenerated values, and what
the virtual-RTSA chapter's findings (:mod:`rtsa.surgery.published`, 5.5-5.6 and the conclusions)
share with them: the row (:class:`Finding`, :data:`FINDING_COLUMNS`), the load text, the judging
helpers and the thesis's reasons both chapters cite.

One row per checkable statement: the finding (in our words, with its section of the thesis;
docs/sources.md lists the published values), the regenerated value computed here from the
results files, whether they agree, a generated sentence where they do not, the thesis's own
explanation where it gives one (summarised), and the files and columns each row read.
Loads are given in newtons and in percent body weight. The table reports; nothing is tuned to
make a row agree (the judging thresholds are config ``msk.published``, stated in the rows).

"At 30/60/90 deg" always means the thesis's elevation angle (``arm_elevation_deg``: vertical vs
the line from the GH centre to the hand's centre of mass), whatever x axis the frames use.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd

from rtsa.msk import targets
from rtsa.msk.stage import percent_body_weight
from rtsa.msk.vocabulary import ABDUCTION, ACTIVE, FLEXION, MODEL_NAMES, MOTIONS, SHRUG

FINDING_COLUMNS = targets.PUBLISHED.columns  # the findings tables' columns (both chapters': their contracts)

# The thesis's own explanations of a result, in our words (docs/sources.md, "Published results"):
# shown beside a row whose regenerated value disagrees, so that a reader sees the thesis's reason.
REASON_FLEXION = ("Thesis (discussion): the highest loads were found in forward flexion, where in vivo "
                  "measurements (Bergmann et al. 2011) show loads comparable to abduction's; the thesis puts "
                  "this down to the model being set up for abduction (moment arms and wrapping calibrated "
                  "against cadaver measurements in abduction).")
REASON_HAEUFLE = ("Thesis (discussion): Haeufle et al. 2014's constants come from a cat soleus muscle; they "
                  "make the parallel and serial elastic elements stiffer than in the other models, hence "
                  "much higher passive forces.")
REASON_QUALITATIVE = ("Thesis (discussion): the results are to be read as qualitative; for a particular "
                      "patient the values may differ.")


@dataclass
class Finding:
    """One row of a findings table (:data:`FINDING_COLUMNS`)."""

    chapter: str
    finding: str
    thesis: str
    published: str
    regenerated: str
    agrees: str
    note: str = ""
    thesis_reason: str = ""
    files: str = ""
    columns: str = ""
    basis: str = ""  # what was compared: trial(s), statistic (mean, peak, value at an angle), frames
    rule: str = ""  # how the row was judged (config msk.published), and what of the statement it does not test


#: muscles that do not cross the glenohumeral joint (scapulothoracic: thorax or clavicle to scapula),
#: left out when the thesis's "most active muscle" is compared by force among the shoulder's muscles
SCAPULOTHORACIC = ("Trapezius", "Serratus", "Rhomboideus", "LevatorScapulae", "PectoralisMinor")


def crosses_glenohumeral(muscle: str) -> bool:
    return not muscle.startswith(SCAPULOTHORACIC)


def rank_verdict(values: dict, top, bottom, tie_rel: float) -> str:
    """``top`` has the largest and ``bottom`` the smallest of ``values``: yes / no, and "tie" where
    the place is held by another value within ``tie_rel`` of it (a near-tie is not an order)."""
    hi, lo = max(values.values()), min(values.values())
    out = []
    for name, best, better in ((top, hi, lambda v: v > hi * (1 - tie_rel)), (bottom, lo, lambda v: v < lo * (1 + tie_rel))):
        if name not in values:
            out.append("n/a")
        elif values[name] == best:
            out.append("yes")
        else:
            out.append("tie" if better(values[name]) else "no")
    return "no" if "no" in out else "tie" if "tie" in out else "n/a" if "n/a" in out else "yes"


def combine(verdicts) -> str:
    """Every part must hold: no if any is no, tie if any is a tie, else yes."""
    verdicts = list(verdicts)
    return "no" if "no" in verdicts else "tie" if "tie" in verdicts else "yes"


def agrees(ok) -> str:
    """The ``agrees`` column: yes / no, n/a for no judgement (None)."""
    if ok is None:
        return "n/a"
    return "yes" if bool(ok) else "no"


def reserve_dominated(table: pd.DataFrame, fraction: float | None) -> pd.Series:
    """The active frames whose reserve torque exceeds ``fraction`` of the torque the joint needs
    there (the projected gravity torque, ``reserve_fraction``): the reserves, not the muscles,
    carry them. Passive frames never are (the passive analysis balances no gravity: its reserve
    torque is the elastic torque the joint's structures carry, docs/msk.md). ``None``: no rule."""
    if fraction is None or "reserve_fraction" not in table or table["mode"].iat[0] != ACTIVE:
        return pd.Series(False, index=table.index)
    return table["reserve_fraction"].astype(float) > fraction


class Loads:
    """Load tables by (state, model, trial, mode), each remembered with its path; with
    ``dominated_fraction`` the reserve-dominated frames (:func:`reserve_dominated`) are left out
    of the tables and counted (:meth:`dropped`)."""

    def __init__(self, paths, dominated_fraction: float | None = None):
        self.tables, self.paths, self.n_dropped = {}, {}, {}
        for p in paths:
            t = targets.LOAD.read(p)
            key = (t["state"].iat[0], t["model"].iat[0], t["trial"].iat[0], t["mode"].iat[0])
            out = reserve_dominated(t, dominated_fraction)
            self.tables[key], self.paths[key], self.n_dropped[key] = t[~out], str(p), int(out.sum())

    def dropped(self, state, model, trials, mode=ACTIVE) -> int:
        """Reserve-dominated frames left out of these trials' tables."""
        return sum(self.n_dropped.get((state, model, t, mode), 0) for t in trials)

    def get(self, state, model, trial, mode=ACTIVE):
        return self.tables.get((state, model, trial, mode))

    def path(self, state, model, trial, mode=ACTIVE):
        return self.paths[(state, model, trial, mode)]

    def trials_of(self, files) -> str:
        """The trials and models of some of the tables' paths in words:
        ``abd01, abd02, abd03 (Thelen 2003, active)``."""
        key = {p: k for k, p in self.paths.items()}
        by = {}
        for f in files:
            _, model, trial, mode = key[str(f)]
            by.setdefault((MODEL_NAMES.get(model, model), mode), []).append(trial)
        trials = {tuple(dict.fromkeys(ts)) for ts in by.values()}
        modes = {mode for _, mode in by}
        if len(by) > 1 and len(trials) == 1 and len(modes) == 1:  # the same trials of every model
            return f"{', '.join(trials.pop())} ({', '.join(m for m, _ in by)}; {modes.pop()})"
        return "; ".join(f"{', '.join(dict.fromkeys(ts))} ({m}, {mode})" for (m, mode), ts in by.items())


def at_angle(table: pd.DataFrame, angle: float, tolerance: float, column: str = "R_N") -> float:
    """``column`` at the frame nearest ``angle`` of the thesis's elevation angle
    (arm_elevation_deg), NaN when no frame is within ``tolerance`` (or the angle is above the
    raising phase's maximum by more than it)."""
    e = table["arm_elevation_deg"].to_numpy(float)
    i = int(np.argmin(np.abs(e - angle)))
    return float(table[column].iat[i]) if abs(e[i] - angle) <= tolerance else float("nan")


class LoadText:
    """A force as the rows print it: newtons and percent body weight (``n``)."""

    def __init__(self, body_mass_kg):
        self.m = body_mass_kg

    def n(self, v) -> str:
        if not np.isfinite(v):
            return "n/a"
        return f"{v:.0f} N ({float(percent_body_weight(v, self.m)):.0f} % BW)"


def approx(value, target, rel):
    """"About ``target``": within ``rel`` of it (None without a value)."""
    if not np.isfinite(value):
        return None
    return abs(value - target) <= rel * abs(target)


def approx_note(value, target, what, unit="N"):
    """The note of a row whose value is not about the published one."""
    if not np.isfinite(value):
        return f"{what}: no regenerated value."
    return (f"The regenerated {what} is {value:.0f} {unit}, {100 * value / target:.0f} % of the published "
            f"{target:g} {unit}.")


# --------------------------------------------------------------------------- 5.3-5.4 (msk chapter)
def msk_rows(paths, *, figure_trial: dict, trials: dict, reference_model: str, body_mass_kg: float,
             published: dict, tolerance: float) -> pd.DataFrame:
    """Rows of the joint-load chapter from the anatomical load tables ``paths``."""
    dom = published.get("reserve_dominated_fraction")
    L = Loads(paths, dom)
    f = LoadText(body_mass_kg)
    rel, spread_rel = published["approx_rel"], published["trials_spread_rel"]
    tie = published.get("tie_rel", 0.0)

    def left_out(model, trials):
        n = L.dropped("anatomical", model, trials)
        return f" ({n} reserve-dominated frames left out)" if n else ""

    frames_rule = ("" if dom is None else f"; frames whose reserve torque exceeds {100 * dom:g} % of the gravity torque "
                   "(reserve-dominated) left out")
    about = f"agrees when within +-{100 * rel:g} % of the published value"
    ref = reference_model
    models = sorted({k[1] for k in L.tables})
    by_motion = {m: [t for t, mm in trials.items() if mm == m] for m in MOTIONS}
    rows = []

    # model order, per motion (figure trials, active peak)
    parts, verdicts, files, notes = [], [], [], []
    for motion in MOTIONS:
        tr = figure_trial[motion]
        peaks = {m: float(L.get("anatomical", m, tr)["R_N"].max()) for m in models if L.get("anatomical", m, tr) is not None}
        files += [L.path("anatomical", m, tr) for m in peaks]
        hi, lo = max(peaks, key=peaks.get), min(peaks, key=peaks.get)
        parts.append(f"{motion}: " + ", ".join(f"{MODEL_NAMES.get(m, m)} {peaks[m]:.0f} N{left_out(m, [tr])}" for m in
                                              sorted(peaks, key=peaks.get, reverse=True)))
        verdicts.append(rank_verdict(peaks, "haeufle", "thelen", tie))
        if verdicts[-1] != "yes":
            notes.append(f"in {motion} the highest peak is {MODEL_NAMES.get(hi, hi)}'s, the lowest "
                         f"{MODEL_NAMES.get(lo, lo)}'s" + (" (within the tie tolerance)" if verdicts[-1] == "tie" else ""))
    verdict = combine(verdicts)
    rows.append(Finding("msk", "Highest load with Haeufle 2014, lowest with Thelen 2003, in all motions", "5.3",
                    "Haeufle highest, Thelen lowest", "; ".join(parts), verdict,
                    ("Regenerated: " + "; ".join(notes) + ".") if notes else "", REASON_HAEUFLE if verdict == "no" else "",
                    "; ".join(files), "R_N (peak, active)",
                    f"peak R_N over the raising phase of {L.trials_of(files)}, per model{frames_rule}",
                    f"the order of the peaks; two peaks within {100 * tie:g} % of each other are a tie, so a "
                    "statement of highest / lowest reads 'tie' there"))

    # loads at 90 deg of abduction (the thesis's angle), mean over the abduction trials
    def at90(model):
        vals = [at_angle(L.get("anatomical", model, t), 90.0, tolerance) for t in by_motion[ABDUCTION]
                if L.get("anatomical", model, t) is not None]
        fl = [L.path("anatomical", model, t) for t in by_motion[ABDUCTION] if L.get("anatomical", model, t) is not None]
        vals = [v for v in vals if np.isfinite(v)]
        return (float(np.mean(vals)) if vals else float("nan")), fl

    v, fl = at90(ref)
    a = approx(v, 800.0, rel)
    at90_basis = (f"R_N at the frame nearest 90 deg of arm elevation (within +-{tolerance:g} deg), mean over "
                  "{trials}" + frames_rule)
    rows.append(Finding("msk", "Thelen 2003: about 800 N at 90 deg of abduction", "discussion", "~800 N", f.n(v), agrees(a),
                    "" if a else approx_note(v, 800.0, "load at 90 deg of abduction"), REASON_QUALITATIVE if a is False else "",
                    "; ".join(fl), "R_N at arm_elevation_deg = 90 (active, mean over the abduction trials)",
                    at90_basis.format(trials=L.trials_of(fl)), about))
    inside = None if not np.isfinite(v) else 500.0 <= v <= 900.0
    rows.append(Finding("msk", "Thelen 2003 comparable to Bergmann et al. 2007's in vivo 500-900 N at 90 deg of abduction",
                    "discussion", "500-900 N", f.n(v), agrees(inside),
                    "" if inside else f"The regenerated load is {'below' if v < 500 else 'above'} the in vivo range.",
                    "", "; ".join(fl), "R_N at arm_elevation_deg = 90 (active)", at90_basis.format(trials=L.trials_of(fl)),
                    "agrees when inside the published range"))
    for model, target, kind, text in (("mclean", 2000.0, "approx", "McLean 2003: nearly 2000 N at 90 deg of abduction"),
                                      ("geyer", 2000.0, "above", "Geyer 2003/2010: over 2000 N at 90 deg of abduction")):
        if model not in models:
            continue
        v, fl = at90(model)
        a = approx(v, target, rel) if kind == "approx" else (None if not np.isfinite(v) else v > target)
        rows.append(Finding("msk", text, "discussion", ("~" if kind == "approx" else "> ") + f"{target:.0f} N", f.n(v),
                        agrees(a), "" if a else approx_note(v, target, f"{MODEL_NAMES[model]} load at 90 deg"),
                        REASON_QUALITATIVE if a is False else "", "; ".join(fl), "R_N at arm_elevation_deg = 90 (active)",
                        at90_basis.format(trials=L.trials_of(fl)), about if kind == "approx" else "agrees when above the value"))
    if "haeufle" in models:
        tr = figure_trial[ABDUCTION]
        t = L.get("anatomical", "haeufle", tr)
        v = float(t["R_N"].max())
        a = approx(v, 6000.0, rel)
        rows.append(Finding("msk", "Haeufle 2014: values up to 6000 N in abduction", "discussion", "up to ~6000 N",
                        f.n(v) + " (peak)" + left_out("haeufle", [tr]), agrees(a), "" if a else approx_note(v, 6000.0, "Haeufle peak in abduction"),
                        REASON_HAEUFLE if a is False else "", L.path("anatomical", "haeufle", tr), "R_N (peak, active)",
                        f"peak R_N over the raising phase of {L.trials_of([L.path('anatomical', 'haeufle', tr)])}{frames_rule}",
                        about + " (the peak read as the 'up to' value)"))

    # the most active muscle: by force among the muscles crossing the glenohumeral joint (the
    # thesis's Fig. 85-87 argument); the largest mean activation of all muscles is shown beside it
    parts, ok, files = [], True, []
    for motion in MOTIONS:
        t = L.get("anatomical", ref, figure_trial[motion])
        gh = [c for c in t.columns if c.startswith("F:") and crosses_glenohumeral(c[2:])]
        acts = t[[c for c in t.columns if c.startswith("a:")]].mean()
        files.append(L.path("anatomical", ref, figure_trial[motion]))
        if gh:
            forces = t[gh].mean()
            top = forces.idxmax()[2:]
            parts.append(f"{motion}: {top} (mean F = {forces.max():.0f} N; largest mean a of all muscles: "
                         f"{acts.idxmax()[2:]} {acts.max():.2f})")
        else:  # no forces in the table: activation alone
            top = acts.idxmax()[2:]
            parts.append(f"{motion}: {top} (mean a = {acts.max():.2f})")
        ok &= top == "DeltoideusScapula_M"
    rows.append(Finding("msk", "The middle deltoid is the most active muscle in abduction, flexion and shrugging", "5.3",
                    "DeltoideusScapula_M", "; ".join(parts), agrees(ok),
                    "" if ok else "Another glenohumeral muscle has the largest mean force in at least one motion.", "",
                    "; ".join(files), "F:<muscle>, a:<muscle> (mean over the frames, active)",
                    f"mean muscle force over the raising phase of {L.trials_of(files)}, among the muscles crossing the "
                    "glenohumeral joint (trapezius, serratus anterior, rhomboids, levator scapulae and pectoralis "
                    "minor left out); mean activation of all muscles shown, not judged",
                    "agrees when the middle deltoid has the largest mean force in every motion"))

    # peaks of the reference model per motion (max over trials)
    def peak(motion):
        vals = {t: float(L.get("anatomical", ref, t)["R_N"].max()) for t in by_motion[motion]
                if L.get("anatomical", ref, t) is not None}
        return max(vals.values()), [L.path("anatomical", ref, t) for t in vals]

    p_abd, f_abd = peak(ABDUCTION)
    p_flx, f_flx = peak(FLEXION)
    p_shr, f_shr = peak(SHRUG)
    a = approx(p_flx, 1600.0, rel)
    rows.append(Finding("msk", "Forward flexion reaches up to about 1600 N (Thelen 2003)", "5.4", "~1600 N",
                    f.n(p_flx) + " (peak over the flexion trials)", agrees(a),
                    "" if a else approx_note(p_flx, 1600.0, "flexion peak"), REASON_FLEXION,
                    "; ".join(f_flx), "R_N (peak, active)", f"peak R_N over the raising phase of {L.trials_of(f_flx)}, the "
                    "largest of the trials", about))
    ratio = p_flx / p_abd
    a = approx(ratio, 2.0, rel)
    rows.append(Finding("msk", "Flexion load double that of abduction; higher in flexion than in abduction", "5.3, 5.4",
                    "flexion / abduction ~2", f"{ratio:.2f} ({f.n(p_flx)} / {f.n(p_abd)})", agrees(a),
                    "" if a else (f"Flexion's peak is {ratio:.2f} times abduction's"
                                  + (" (higher, but not double)." if ratio > 1 else " (not higher).")),
                    REASON_FLEXION, "; ".join(f_flx + f_abd), "R_N (peak, active)",
                    f"peak R_N over the raising phase, the largest of the trials: {L.trials_of(f_flx + f_abd)}",
                    f"ratio of the peaks, {about}; 'higher' holds with it"))
    a = approx(p_shr, 200.0, rel)
    rows.append(Finding("msk", "Shrugging: only around 200 N", "5.4", "~200 N", f.n(p_shr) + " (peak over the shrug trials)",
                    agrees(a), "" if a else approx_note(p_shr, 200.0, "shrug peak"), "", "; ".join(f_shr), "R_N (peak, active)",
                    f"peak R_N over the raising phase of {L.trials_of(f_shr)}, the largest of the trials{frames_rule}", about))
    ok = p_shr < p_abd and p_shr < p_flx
    rows.append(Finding("msk", "Shrugging loads the joint less than abduction and flexion", "5.3", "shrug < abduction, flexion",
                    f"shrug {f.n(p_shr)}, abduction {f.n(p_abd)}, flexion {f.n(p_flx)}", agrees(ok),
                    "" if ok else "Regenerated shrug peak is not below both.", "", "; ".join(f_shr + f_abd + f_flx),
                    "R_N (peak, active)", f"peak R_N over the raising phase, the largest of the trials: {L.trials_of(f_shr + f_abd + f_flx)}{frames_rule}",
                    "agrees when the shrug peak is below both"))

    # the trials agree
    parts, ok, files = [], True, []
    for motion, ts in by_motion.items():
        means = [float(L.get("anatomical", ref, t)["R_N"].mean()) for t in ts if L.get("anatomical", ref, t) is not None]
        files += [L.path("anatomical", ref, t) for t in ts if L.get("anatomical", ref, t) is not None]
        if len(means) < 2:
            continue
        s = (max(means) - min(means)) / np.mean(means)
        parts.append(f"{motion}: means {', '.join(f'{m:.0f}' for m in means)} N, spread {100 * s:.0f} %")
        ok &= s <= spread_rel
    rows.append(Finding("msk", "The three trials of each motion agree (kinematics has no significant influence)", "5.4",
                    f"spread of the trials' mean load <= {100 * spread_rel:.0f} %", "; ".join(parts), agrees(ok),
                    "" if ok else "At least one motion's trials differ by more than the threshold.", "",
                    "; ".join(files), "R_N (mean over the raising phase, active)",
                    f"mean R_N over the raising phase of each trial: {L.trials_of(files)}{frames_rule}",
                    f"agrees when (max - min) of the trials' means is at most {100 * spread_rel:g} % of their mean; "
                    "'no significant influence' is not tested statistically"))
    return pd.DataFrame([asdict(r) for r in rows], columns=FINDING_COLUMNS)
