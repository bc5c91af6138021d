"""Figures of the cohort stage drawn from the cached tables of a synthetic cohort."""

from __future__ import annotations

import copy

import matplotlib.pyplot as plt
import pytest
from matplotlib.patches import Ellipse
from conftest import load_config, make_synthetic_cohort

from rtsa.cohort.statistics import cohort_statistics
from rtsa.figures import cohort as figs

COHORT = load_config()["cohort"]


@pytest.fixture()
def tables(repo_config):
    return cohort_statistics(make_synthetic_cohort(), copy.deepcopy(repo_config["cohort"]))


@pytest.fixture()
def captured(monkeypatch):
    """Keep the figure instead of writing it, to look at what was drawn."""
    seen = []

    def fake_save(fig, stem, style=None):
        seen.append(fig)
        return [stem]

    monkeypatch.setattr(figs, "save", fake_save)
    yield seen
    for f in seen:
        plt.close(f)


def test_every_figure_writes_pdf_and_png(tables, tmp_path, repo_config):
    cohort = make_synthetic_cohort()
    st = tables["statistics"]
    style = {**repo_config["figures"], "dpi": 60}
    written = []
    bin_mm, alpha = COHORT["histogram_bin_mm"], COHORT["alpha"]
    written += figs.fig73_cor_histogram(cohort, st, tmp_path / "fig73", style, bin_mm=bin_mm)
    written += figs.fig74_prolongation_histogram(cohort, st, tmp_path / "fig74", style, bin_mm=bin_mm)
    written += figs.fig75_sex(cohort, st, tmp_path / "fig75", style)
    written += figs.fig76_side(cohort, st, tmp_path / "fig76", style)
    written += figs.fig77_glenosphere(cohort, st, tmp_path / "fig77", style)
    written += figs.fig78_indication(cohort, st, tmp_path / "fig78", style, order=["CTA", "OA"])
    written += figs.fig79_surgeon(cohort, st, tmp_path / "fig79", style, order=[])
    written += figs.fig80_pearson(cohort, st, tables["fit_lines"], tmp_path / "fig80", style)
    written += figs.fig81_correlation_matrix(tables["correlations"], tmp_path / "fig81", style, alpha=alpha)
    assert len(written) == 18 and all(p.stat().st_size > 1000 for p in written)


def test_surgeon_plot_keeps_left_out_one_member_groups(tables, captured):
    figs.fig79_surgeon(make_synthetic_cohort(), tables["statistics"], "x", order=[])
    ax = captured[0].axes[0]
    ticks = [t.get_text() for t in ax.get_xticklabels()]
    assert len(ticks) == 6
    assert [t for t in ticks if "not tested" in t] == ["S5\n(n = 1)\nnot tested", "S6\n(n = 1)\nnot tested"]
    assert "F(3, 26)" in ax.get_title()


def test_indication_plot_draws_the_one_member_group_as_not_tested(tables, captured):
    figs.fig78_indication(make_synthetic_cohort(), tables["statistics"], "x", order=["CTA", "OA", "OCD", "PA", "PTD", "RA"])
    ax = captured[0].axes[0]
    ticks = [t.get_text() for t in ax.get_xticklabels()]
    assert [t for t in ticks if "not tested" in t] == ["PA\n(n = 1)\nnot tested"]   # a group of one has no variance
    assert "F(4, 26)" in ax.get_title()
    # 32 shoulders drawn as points (PathCollections hold one offset per point; means are extra)
    points = sum(len(c.get_offsets()) for c in ax.collections if c.get_sizes()[0] in (10, 18))
    assert points == 32


def test_correlation_matrix_has_ellipses_only_for_significant_cells(tables, captured):
    cm = tables["correlations"]
    figs.fig81_correlation_matrix(cm, "x", alpha=0.05)
    ax = captured[0].axes[0]
    ellipses = [p for p in ax.patches if isinstance(p, Ellipse)]
    off = cm[cm.var_x != cm.var_y]
    assert len(ellipses) == int((off["p"] < 0.05).sum()) > 0
    texts = [t.get_text() for t in ax.texts]
    assert sum(t.replace(".", "", 1).isdigit() for t in texts) == len(off)   # a p-value in every off-diagonal box


def test_histogram_gaussian_uses_the_statistics_table(tables, captured):
    st = tables["statistics"].copy()
    figs.fig73_cor_histogram(make_synthetic_cohort(), st, "x", bin_mm=2.0)
    mean = st[(st.name == "descriptive") & (st.variable == "cor_medial_mm")]["estimate"].item()
    line = captured[0].axes[0].lines[0]
    x, y = line.get_xdata(), line.get_ydata()
    assert x[y.argmax()] == pytest.approx(mean, abs=0.2)
