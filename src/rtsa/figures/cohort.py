"""Figures of the cohort statistics (thesis Fig. 73-81): cached tables in, figure out.

Each function reads the cohort table and the statistics tables of ``rtsa.cohort.statistics``
(never recomputes a test) and writes ``stem.<fmt>`` with :func:`rtsa.figures.style.save`.
"""

from __future__ import annotations

import math

import matplotlib
import numpy as np
import pandas as pd
from matplotlib.patches import Ellipse, Rectangle
from scipy import stats

from rtsa.cohort import SHORT_LABELS, axis_label
from rtsa.figures.style import GROUP_COLOURS, new_figure, save

GROUP_LABELS = {"F": "F", "M": "M", "L": "L", "R": "R", "concentric": "concentric", "eccentric": "eccentric"}
EXCLUDED_COLOUR = "#9a9a9a"


def _row(statistics: pd.DataFrame, name: str, variable: str | None = None) -> pd.Series:
    sel = statistics["name"] == name
    if variable is not None:
        sel &= statistics["variable"] == variable
    rows = statistics[sel]
    if rows.empty:
        raise KeyError(f"statistics table has no row {name}" + (f"/{variable}" if variable else ""))
    return rows.iloc[0]


def _p(p: float) -> str:
    if p is None or (isinstance(p, float) and math.isnan(p)):
        return "p = NA"
    return "p < 0.001" if p < 0.001 else f"p = {p:.3f}"


def _histograms(cohort, statistics, columns, stem, style, bin_mm):
    fig, axes = new_figure(style, 1, len(columns), aspect=0.36 if len(columns) == 3 else 0.42, sharey=True)
    axes = np.atleast_1d(axes)
    palette = matplotlib.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, col, colour in zip(axes, columns, palette):
        x = cohort[col].dropna().to_numpy(float)
        bins = np.arange(np.floor(x.min() / bin_mm) * bin_mm, np.ceil(x.max() / bin_mm) * bin_mm + bin_mm, bin_mm)
        if len(bins) < 2:
            bins = np.array([x.min() - bin_mm / 2, x.min() + bin_mm / 2])
        ax.hist(x, bins=bins, color=colour, alpha=0.35, edgecolor="white", linewidth=0.4, label="shoulders")
        d = _row(statistics, "descriptive", col)
        sw = _row(statistics, "shapiro_wilk", col)
        grid = np.linspace(bins[0] - 2 * bin_mm, bins[-1] + 2 * bin_mm, 300)
        ax.plot(grid, d["n"] * bin_mm * stats.norm.pdf(grid, d["estimate"], d["sd"]), color=colour,
                label=f"Gaussian fit ({d['estimate']:.1f} ± {d['sd']:.1f} mm)")
        ax.set_title(f"Shapiro-Wilk W = {sw['statistic']:.3f}, {_p(sw['p'])}", fontsize=matplotlib.rcParams["font.size"])
        ax.set_xlabel(axis_label(col))
        ax.legend(loc="upper left")
    axes[0].set_ylim(0, axes[0].get_ylim()[1] * 1.45)  # room for the legends above the bars (y is shared)
    axes[0].set_ylabel("Number of shoulders [-]")
    return save(fig, stem, style)


def fig73_cor_histogram(cohort, statistics, stem, style=None, *, bin_mm: float):
    """Histograms of the medial and inferior shift of the COR with the fitted Gaussians."""
    return _histograms(cohort, statistics, ["cor_medial_mm", "cor_inferior_mm"], stem, style, bin_mm)


def fig74_prolongation_histogram(cohort, statistics, stem, style=None, *, bin_mm: float):
    """Histograms of the humerus prolongation (axial), lateral shift and total prolongation."""
    return _histograms(cohort, statistics, ["prolongation_axial_mm", "prolongation_lateral_mm",
                                            "prolongation_total_mm"], stem, style, bin_mm)


def _group_panel(ax, cohort, outcome, column, groups, excluded=()):
    """Box plot + every shoulder as a point; a one-member group is its single point and mean."""
    rng = np.random.default_rng(0)  # fixed jitter: the figure is reproducible
    palette = matplotlib.rcParams["axes.prop_cycle"].by_key()["color"]
    ticks = []
    for i, g in enumerate(groups):
        y = cohort.loc[cohort[column].astype(str) == str(g), outcome].dropna().to_numpy(float)
        colour = EXCLUDED_COLOUR if g in excluded else GROUP_COLOURS.get(g, palette[i % len(palette)])
        if y.size >= 2:
            ax.boxplot([y], positions=[i], widths=0.5, showfliers=False, patch_artist=True,
                       boxprops={"facecolor": matplotlib.colors.to_rgba(colour, 0.18), "edgecolor": colour,
                                 "linewidth": 0.8},
                       medianprops={"color": colour, "linewidth": 1.0}, whiskerprops={"color": colour},
                       capprops={"color": colour})
        if y.size:
            ax.scatter(i + rng.uniform(-0.12, 0.12, y.size) * (y.size > 1), y, s=10 if y.size > 1 else 18,
                       color=colour, alpha=0.8, linewidths=0, zorder=3)
            if y.size > 1:  # the mean of a one-member group is its point
                ax.scatter([i], [y.mean()], marker="D", s=16, facecolor="white", edgecolor="black",
                           linewidths=0.7, zorder=4)
        name = GROUP_LABELS.get(g, g)
        ticks.append(f"{name}\n(n = {y.size})" + ("\nnot tested" if g in excluded else ""))
    ax.set_xticks(range(len(groups)), ticks)
    ax.set_xlim(-0.6, len(groups) - 0.4)
    ax.set_ylabel(axis_label(outcome))


def _two_groups(cohort, statistics, key, column_label, stem, style):
    r = _row(statistics, f"welch_t_{key}")
    a, b = str(r["groups"]).split("-", 1)
    column = {"sex": "sex", "side": "side", "glenosphere": "glenosphere"}[key]
    fig, ax = new_figure(style, width="single_column", aspect=0.85)
    _group_panel(ax, cohort, r["variable"], column, [a, b])
    if math.isnan(r["p"]):
        text = "not tested (a group has < 2 shoulders)"
    else:
        text = (f"difference = {r['estimate']:.2f} mm, {_p(r['p'])}\n"
                f"t({r['df1']:.2f}) = {r['statistic']:.2f}, Cohen's d = {r['effect_size']:.2f}")
    ax.set_title(text, fontsize=matplotlib.rcParams["font.size"] - 1)
    ax.set_xlabel(column_label)
    return save(fig, stem, style)


def fig75_sex(cohort, statistics, stem, style=None):
    return _two_groups(cohort, statistics, "sex", "Sex (F = female, M = male)", stem, style)


def fig76_side(cohort, statistics, stem, style=None):
    return _two_groups(cohort, statistics, "side", "Operated side (L = left, R = right)", stem, style)


def fig77_glenosphere(cohort, statistics, stem, style=None):
    return _two_groups(cohort, statistics, "glenosphere", "Glenosphere", stem, style)


def _many_groups(cohort, statistics, key, column, order, xlabel, stem, style):
    r = _row(statistics, f"anova_{key}")
    tested = [g for g in str(r["groups"]).split(",") if g and g != "nan"]
    present = sorted(cohort[column].dropna().astype(str).unique())
    order = [str(g) for g in (order or []) if str(g) in present]
    groups = order + [g for g in present if g not in order]
    excluded = [g for g in groups if g not in tested]
    fig, ax = new_figure(style, aspect=0.45)
    _group_panel(ax, cohort, r["variable"], column, groups, excluded)
    if math.isnan(r["p"]):
        ax.set_title("not tested", fontsize=matplotlib.rcParams["font.size"])
    else:
        t = _row(statistics, f"tukey_{key}")
        ax.set_title(f"one-way ANOVA over {len(tested)} groups: F({r['df1']:.0f}, {r['df2']:.0f}) = "
                     f"{r['statistic']:.2f}, {_p(r['p'])}; Tukey HSD {t['groups']}: {_p(t['p'])}",
                     fontsize=matplotlib.rcParams["font.size"])
    ax.set_xlabel(xlabel)
    return save(fig, stem, style)


def fig78_indication(cohort, statistics, stem, style=None, *, order):
    return _many_groups(cohort, statistics, "indication", "indication", order, "Indication", stem, style)


def fig79_surgeon(cohort, statistics, stem, style=None, *, order):
    return _many_groups(cohort, statistics, "surgeon", "surgeon", order, "Surgeon", stem, style)


def fig80_pearson(cohort, statistics, lines, stem, style=None, colour_by: str = "indication"):
    """Outcome against each Pearson predictor (2 x 2), points coloured by indication, OLS line + 95 % band."""
    rows = statistics[statistics["name"].str.startswith("pearson_")]
    predictors = [n.removeprefix("pearson_") for n in rows["name"]]
    ncols = 2
    nrows = max(1, math.ceil(len(predictors) / ncols))
    fig, axes = new_figure(style, nrows, ncols, aspect=0.42 * nrows, sharey=True)
    axes = np.atleast_1d(axes).ravel()
    palette = matplotlib.rcParams["axes.prop_cycle"].by_key()["color"]
    levels = sorted(cohort[colour_by].dropna().astype(str).unique())
    colours = {g: palette[i % len(palette)] for i, g in enumerate(levels)}
    for ax, var, (_, r) in zip(axes, predictors, rows.iterrows()):
        outcome = r["variable"]
        band = lines[lines["predictor"] == var]
        ax.fill_between(band["x"], band["ci_low"], band["ci_high"], color="#1f4e79", alpha=0.15, linewidth=0)
        ax.plot(band["x"], band["fit"], color="#1f4e79")
        for g in levels:
            d = cohort[cohort[colour_by].astype(str) == g]
            ax.scatter(d[var], d[outcome], s=12, color=colours[g], label=g, linewidths=0, alpha=0.9, zorder=3)
        words = (f"R({int(r['df1'])}) = {r['estimate']:.2f}, {_p(r['p'])}" if pd.notna(r["estimate"])
                 else "not computable: " + str(r["sentence"]).rpartition("not computable: ")[2].rstrip("."))
        ax.text(0.03, 0.96, words, transform=ax.transAxes,
                va="top", zorder=5, bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8, "pad": 1.5})
        ax.set_xlabel(axis_label(var))
    for ax in axes[len(predictors):]:
        ax.set_visible(False)
    for i in range(0, len(predictors), ncols):
        axes[i].set_ylabel(axis_label(rows.iloc[0]["variable"]))
    lo, hi = axes[0].get_ylim()
    axes[0].set_ylim(lo, hi + 0.12 * (hi - lo))  # room for the R, p line (axes share y)
    handles, names = axes[0].get_legend_handles_labels()
    fig.legend(handles, names, title="Indication", loc="outside lower center", ncols=len(levels))
    return save(fig, stem, style)


def fig81_correlation_matrix(correlations: pd.DataFrame, stem, style=None, *, alpha: float):
    """Pearson r of every pair: p-value printed in each box, an ellipse (inclination and colour by the
    sign and size of r, as R's corrplot method "ellipse") only where p < alpha."""
    variables = list(dict.fromkeys(correlations["var_x"]))
    k = len(variables)
    idx = {v: i for i, v in enumerate(variables)}
    fig, ax = new_figure(style, aspect=0.8)
    cmap = matplotlib.colormaps["RdBu_r"]
    norm = matplotlib.colors.Normalize(-1, 1)
    for row in correlations.itertuples():
        i, j = idx[row.var_y], idx[row.var_x]  # row = y (top to bottom), column = x
        ax.add_patch(Rectangle((j - 0.5, i - 0.5), 1, 1, facecolor="white", edgecolor="#cccccc", linewidth=0.5))
        if row.var_x == row.var_y:
            ax.text(j, i, SHORT_LABELS.get(row.var_x, row.var_x).replace(" ", "\n"), ha="center", va="center",
                    fontsize=matplotlib.rcParams["font.size"] - 2.5)
            continue
        if row.p < alpha:
            r = float(row.r)
            ax.add_patch(Ellipse((j, i), width=0.9 * math.sqrt(1 + abs(r)), height=0.9 * math.sqrt(1 - abs(r)) + 0.02,
                                 angle=-45 if r > 0 else 45, facecolor=cmap(norm(r)), edgecolor="none", alpha=0.9))
        ax.text(j, i, f"{row.p:.2f}", ha="center", va="center", fontsize=matplotlib.rcParams["font.size"] - 2)
    ax.set_xlim(-0.5, k - 0.5)
    ax.set_ylim(k - 0.5, -0.5)  # first variable on top, as a matrix is printed
    ax.set_aspect("equal")
    labels = [SHORT_LABELS.get(v, v) for v in variables]
    ax.set_xticks(range(k), labels, rotation=60, ha="right")
    ax.set_yticks(range(k), labels)
    for side in ("top", "right", "left", "bottom"):
        ax.spines[side].set_visible(False)
    sm = matplotlib.cm.ScalarMappable(norm=norm, cmap=cmap)
    fig.colorbar(sm, ax=ax, shrink=0.8, label="Pearson correlation coefficient r [-]")
    ax.set_title(f"Numbers: p-values; ellipses only where p < {alpha:g}",
                 fontsize=matplotlib.rcParams["font.size"] - 1)
    return save(fig, stem, style)
