"""Inter-observer agreement: ICC(2,1) of Shrout & Fleiss (1979).

ICC(2,1) is the two-way random-effects, single-rater, absolute-agreement coefficient; in
pingouin's (and McGraw & Wong's) naming it is ``ICC(A,1)`` (older pingouin: ``ICC2``). The
95 % CI is the F-based interval of Shrout & Fleiss / McGraw & Wong as pingouin computes it.
Only targets read by every rater enter (a balanced design).
"""

from __future__ import annotations

import pandas as pd
import pingouin as pg

from rtsa.stats.inference import full_precision

ICC21_NAMES = ("ICC(A,1)", "ICC2")


def icc21(data: pd.DataFrame, targets: str, raters: str, ratings: str) -> dict:
    """ICC(2,1) with its 95 % CI, F test and the design it was computed on."""
    d = data[[targets, raters, ratings]].dropna()
    n_raters = d[raters].nunique()
    complete = d.groupby(targets)[raters].nunique()
    keep = complete[complete == n_raters].index
    d = d[d[targets].isin(keep)]
    if len(keep) < 2 or n_raters < 2:
        raise ValueError(f"ICC needs at least 2 targets read by all {n_raters} raters, got {len(keep)}")
    if len(d) < 5:  # the two-way ANOVA under it (pingouin) needs five ratings
        raise ValueError(f"ICC needs at least 5 ratings, got {len(d)} ({len(keep)} radiographs read by all "
                         f"{n_raters} raters)")
    with full_precision():
        res = pg.intraclass_corr(data=d, targets=targets, raters=raters, ratings=ratings)
    row = res[res["Type"].isin(ICC21_NAMES)].iloc[0]
    ci_col = [c for c in res.columns if c.startswith("CI")][0]
    lo, hi = (float(v) for v in row[ci_col])
    return {
        "icc": float(row["ICC"]),
        "ci_low": lo,
        "ci_high": hi,
        "F": float(row["F"]),
        "df1": float(row["df1"]),
        "df2": float(row["df2"]),
        "p": float(row["pval"]),
        "n_targets": int(len(keep)),
        "n_raters": int(n_raters),
        "raters": ",".join(sorted(d[raters].astype(str).unique())),
    }
