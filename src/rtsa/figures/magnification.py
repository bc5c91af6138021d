"""Figures of the magnification study (thesis Fig. 71, 72): tables in, figure out."""

from __future__ import annotations

import textwrap

import numpy as np
import pandas as pd
from scipy import stats

from rtsa.figures.style import GROUP_COLOURS, new_figure, save

LABELS = {"all": "all", "F": "female", "M": "male"}


def _stat(table: pd.DataFrame, name: str, group: str) -> pd.Series:
    row = table[(table["name"] == name) & (table["groups"] == group)]
    if row.empty:
        raise KeyError(f"statistics table has no row {name}/{group}")
    return row.iloc[0]


def fig71_histogram(cohort: pd.DataFrame, statistics: pd.DataFrame, stem, style=None):
    """Histogram of M with the Gaussians of the fitted mean and SD: all, female, male."""
    fig, ax = new_figure(style, aspect=0.5)
    m = cohort["magnification_pct"].to_numpy(float)
    width = 1.0
    bins = np.arange(np.floor(m.min()), np.ceil(m.max()) + width, width)
    ax.hist([cohort.loc[cohort.sex == "F", "magnification_pct"], cohort.loc[cohort.sex == "M", "magnification_pct"]],
            bins=bins, stacked=True, color=[GROUP_COLOURS["F"], GROUP_COLOURS["M"]], alpha=0.35,
            label=["female", "male"], edgecolor="white", linewidth=0.4)
    x = np.linspace(bins[0] - 2, bins[-1] + 2, 300)
    for g in ("all", "F", "M"):
        r = _stat(statistics, "magnification", g)
        y = r["n"] * width * stats.norm.pdf(x, r["estimate"], r["sd"])
        ax.plot(x, y, color=GROUP_COLOURS[g],
                label=f"Gaussian fit, {LABELS[g]} ({r['estimate']:.1f} ± {r['sd']:.1f} %, n = {int(r['n'])})")
    ax.set_xlabel("Radiographic magnification M [%]")
    ax.set_ylabel("Number of radiographs [-]")
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncols=2, frameon=False)  # off the data
    return save(fig, stem, style)


def fig72_regression(cohort: pd.DataFrame, statistics: pd.DataFrame, lines: pd.DataFrame, stem, style=None):
    """M against weight and against height: regression line, 95 % band, Pearson r and p."""
    fig, axes = new_figure(style, 1, 2, aspect=0.42, sharey=True)
    for ax, (var, label, unit) in zip(axes, (("weight_kg", "weight", "kg"), ("height_cm", "height", "cm"))):
        band = lines[lines["predictor"] == var]
        for sex in ("F", "M"):
            d = cohort[cohort.sex == sex]
            ax.scatter(d[var], d["magnification_pct"], s=9, color=GROUP_COLOURS[sex], alpha=0.75,
                       label=LABELS[sex], linewidths=0)
        ax.fill_between(band["x"], band["ci_low"], band["ci_high"], color="#1f4e79", alpha=0.18, linewidth=0)
        ax.plot(band["x"], band["fit"], color="#1f4e79")
        r = _stat(statistics, f"pearson_{label}", "all")
        p = "p < 0.001" if r["p"] < 0.001 else f"p = {r['p']:.3f}"
        text = f"r = {r['estimate']:.2f}, {p}" if r["estimate"] == r["estimate"] else "r not tested"
        ax.set_title(text, fontsize="medium")  # above the panel, off the data
        ax.set_xlabel(f"Patient {label} [{unit}]")
    axes[0].set_ylabel("Radiographic magnification M [%]")
    fig.legend(*axes[1].get_legend_handles_labels(), loc="outside lower center", ncols=2, frameon=False)  # off the data
    return save(fig, stem, style)


def fig108_auto_bland_altman(per_image: pd.DataFrame, agreement: pd.DataFrame, main_observer: str,
                             auto_observer: str, stem, style=None):
    """Bland-Altman plots of the automatic reading: against the main observer (every image both
    read) and against the independent observers' mean (the images they all read). Without an
    agreement (the table's one row says why it is not computable): a figure that says so."""
    if "bland_altman_auto_main" not in set(agreement["name"]):
        fig, ax = new_figure(style, 1, 1, aspect=0.25)
        why = str(agreement["sentence"].iloc[0]) if len(agreement) else "Agreement of the automatic reading not computable."
        ax.text(0.5, 0.5, "\n".join(textwrap.wrap(why, 90)), ha="center", va="center", transform=ax.transAxes)
        ax.set_axis_off()
        return save(fig, stem, style)
    fig, axes = new_figure(style, 1, 2, aspect=0.42, sharey=True)
    wide = per_image.pivot_table(index="image_id", columns="observer", values="magnification_pct")
    independent = [o for o in wide.columns if o not in (main_observer, auto_observer)]
    panels = [("bland_altman_auto_main", wide[main_observer], f"main observer ({main_observer})")]
    if independent:
        panels.append(("bland_altman_auto_independent", wide[independent].dropna().mean(axis=1).reindex(wide.index),
                       "independent observers' mean"))
    for ax, (name, ref, label) in zip(axes, panels):
        ok = wide[auto_observer].notna() & ref.notna()
        a, b = wide.loc[ok, auto_observer], ref[ok]
        ax.scatter((a + b) / 2, a - b, s=9, color=GROUP_COLOURS["all"], alpha=0.75, linewidths=0)
        r = agreement[agreement["name"] == name].iloc[0]
        for y, ls, txt in ((r["bias"], "-", "bias"), (r["loa_low"], "--", "-1.96 SD"), (r["loa_high"], "--", "+1.96 SD")):
            ax.axhline(y, color="#1f4e79", linestyle=ls, linewidth=0.8)
            ax.text(1.0, y, f" {txt} {y:+.2f}", transform=ax.get_yaxis_transform(), va="center", ha="left",
                    fontsize="small")
        ax.axhline(0.0, color="0.6", linewidth=0.5)
        ax.set_xlabel(f"Mean of automatic and {label} M [%]")
        ax.set_title(f"n = {int(r['n_targets'])}", fontsize="small")
    axes[0].set_ylabel("Automatic minus manual M [percentage points]")
    for ax in axes[len(panels):]:
        ax.set_visible(False)
    return save(fig, stem, style)
