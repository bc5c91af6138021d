"""The patients chapter's statistics and sentences (docs/patients.md): the predicted load change
of each shoulder's own RTSA at one posture against its measured geometry and the cohort's
variables, with the cohort stage's statistics (the same code as the thesis's chapter 4:
``rtsa.cohort.cohort_statistics`` on rtsa.stats), and the chapter's sentences, every number from
the tables."""

from __future__ import annotations

import pandas as pd

from rtsa.patients.solve import PARAMETERS

#: the outcome of the statistics: the shoulder's predicted change of the joint load [%]
OUTCOME = "predicted_load_change"


def _at(loads: pd.DataFrame, posture: dict) -> pd.DataFrame:
    return loads[(loads["motion"] == posture["motion"]) & (loads["angle_deg"] == float(posture["angle_deg"]))
                 & (loads["mode"] == posture["mode"])]


def statistics_table(loads: pd.DataFrame, cohort: pd.DataFrame, cohort_cfg: dict, posture: dict,
                     columns: list[str]) -> pd.DataFrame:
    """The cohort stage's statistics with the predicted load change at ``posture`` (motion,
    angle_deg, mode) as the outcome: its description, the Welch t-tests and ANOVAs of
    config cohort (sex, side, glenosphere; indication, surgeon) and Pearson correlations with the
    measured geometry and the cohort's predictors. ``columns``: the statistics table's columns.
    Fewer than 3 shoulders: one row saying so."""
    from rtsa.cohort import cohort_statistics

    change = _at(loads, posture).set_index("shoulder_id")["change_pct"].rename(OUTCOME)
    data = cohort.merge(change, left_on="shoulder_id", right_index=True, how="inner")
    if len(data) < 3:
        row = {c: float("nan") for c in columns} | {"name": "not_tested", "variable": OUTCOME, "n": len(data),
                                                    "sentence": f"The predicted load change was not tested: "
                                                                f"{len(data)} shoulder(s), the statistics need 3."}
        return pd.DataFrame([row], columns=columns)
    cfg = {**cohort_cfg, "outcome": OUTCOME, "descriptive": [OUTCOME],
           "pearson": [*PARAMETERS, *[p for p in cohort_cfg["pearson"] if p not in PARAMETERS]],
           "correlation_matrix": [OUTCOME, *PARAMETERS]}
    return cohort_statistics(data, cfg)["statistics"].reindex(columns=columns)


def outside_sentence(row) -> str:
    return (f"{int(row.n_outside)} of {int(row.n_shoulders)} shoulders lie outside the {row.angle_deg:g}-deg "
            f"{row.motion} safe zone ({row.mode}: their own RTSA load above the anatomical load of the same "
            f"posture; median ratio {row.median_ratio:.2f}, largest {row.max_ratio:.2f}).")


def sentences_table(summary: pd.DataFrame, statistics: pd.DataFrame, shortcut: str, posture: dict) -> pd.DataFrame:
    """The chapter's sentences (name, sentence) in order: the shoulders outside the safe zone per
    posture of ``posture``'s mode, the reserve flags, the grid shortcut, the statistics."""
    rows = []
    mode = posture["mode"]
    for r in summary[summary["mode"] == mode].itertuples(index=False):
        rows.append({"name": f"outside_{r.motion}_{r.angle_deg:g}", "sentence": outside_sentence(r)})
    flagged = summary[(summary["mode"] == mode) & (summary["n_reserve_flagged"] > 0)]
    rows.append({"name": "reserve", "sentence": (
        "No shoulder's solve leaned on the reserve actuators beyond the flag's fraction in the "
        f"{mode} mode." if flagged.empty else "The reserve actuators carried more than the flag's fraction in "
        + ", ".join(f"{int(r.n_reserve_flagged)} shoulder(s) at {r.motion} {r.angle_deg:g} deg"
                    for r in flagged.itertuples()) + f" ({mode}).")})
    rows.append({"name": "shortcut", "sentence": shortcut})
    keep = statistics[statistics["name"].astype(str).str.match(r"^(welch_t_|anova_|tukey_|pearson_|not_tested)")]
    rows += [{"name": str(r.name), "sentence": str(r.sentence)} for r in keep.itertuples() if str(r.sentence).strip()]
    return pd.DataFrame(rows, columns=["name", "sentence"])
