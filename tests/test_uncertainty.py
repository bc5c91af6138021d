"""The uncertainty stage (docs/uncertainty.md): the noise model and its perturbations, the
warm-started refit, the cohort statistics across draws, the coverage of the intervals on a
synthetic case with known truth, and how the on-demand target is wired into the workflow."""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
import pytest
from scipy import stats as sps

from conftest import (MIN_EDGE_POINTS, copy_workflow, figure_file, geometry_run_kw, geometry_settings, load_config,
                      project_config, round_trip)
from rtsa.geometry import targets as geometry_targets
from rtsa.geometry.implant import intersect, midline
from rtsa.magnification.annotations import write_edge_annotation
from rtsa.uncertainty import summary, targets
from rtsa.uncertainty.noise import (edge_scatter, outline_normals, perturb_contour, perturb_edge,
                                    pooled_edge_sd, within_edge_sd)
from rtsa.geometry import shoulder as method
from rtsa.uncertainty.refit import Noise, Window, interval_table, refit, warm_settings

COMPONENTS = ["cor_medial_mm", "cor_inferior_mm", "prolongation_axial_mm", "prolongation_lateral_mm"]


# ------------------------------------------------------------------------------ noise model


def _circle(n=400, r=30.0):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.column_stack([r * np.cos(t), r * np.sin(t)])


def test_contour_perturbation_moves_points_along_the_normal_by_the_sd():
    p = _circle()
    rng = np.random.default_rng(1)
    n = outline_normals(p)
    # on a circle the outline normal is radial
    assert np.allclose(np.abs(np.sum(n * p / 30.0, axis=1)), 1.0, atol=1e-3)
    d = np.vstack([perturb_contour(p, 0.35, rng) - p for _ in range(50)])
    nn = np.tile(n, (50, 1))
    normal = np.sum(d * nn, axis=1)
    tangential = d[:, 0] * nn[:, 1] - d[:, 1] * nn[:, 0]
    assert normal.std() == pytest.approx(0.35, rel=0.03)
    assert abs(normal.mean()) < 0.01
    assert np.abs(tangential).max() < 1e-9


def test_contour_perturbation_keeps_the_outline_simple_or_says_why():
    # a thin outline whose sides a large noise makes cross
    x = np.linspace(0, 10, 40)
    thin = np.vstack([np.column_stack([x, np.zeros_like(x)]), np.column_stack([x[::-1], np.full_like(x, 0.05)])])
    with pytest.raises(ValueError, match="simple"):
        perturb_contour(thin, 1.0, np.random.default_rng(0), tries=5)
    assert np.array_equal(perturb_contour(thin, 0.0, np.random.default_rng(0)), thin)


def test_edge_perturbation_is_perpendicular_to_the_edge():
    rng = np.random.default_rng(2)
    d = np.array([np.cos(0.3), np.sin(0.3)])
    p = np.array([5.0, 2.0]) + np.linspace(0, 30, 8)[:, None] * d
    nrm = np.array([-d[1], d[0]])
    moves = np.vstack([perturb_edge(p, 0.05, rng) - p for _ in range(2000)])
    assert (moves @ nrm).std() == pytest.approx(0.05, rel=0.03)
    assert np.abs(moves @ d).max() < 1e-9


@pytest.mark.parametrize("n_points, same_positions", [(2, True), (6, True), (2, False)])
def test_edge_scatter_recovers_the_click_noise(tmp_path, n_points, same_positions):
    """Six observers click n points on each of two straight edges of 60 images with a known SD;
    the diameter is the magnification study's (edge_diameter): the pooled SD of a click is found
    from their disagreement (and, with more than two points per edge, from the points' residuals
    about their own line as well). With the two edges clicked at different positions along the
    edge (as the magnification demo's observers do) the diameter's variance is larger than
    2 sigma^2 / n; the gain of the clicks (diameter_gain) accounts for it."""
    from rtsa.magnification.measure import edge_diameter

    rng = np.random.default_rng(3)
    sd_px, spacing = 0.35, 0.136
    rows = []
    for i in range(60):
        img = f"M{i:03d}"
        x0 = 200 + rng.uniform(-20, 20)
        for obs in ("main", "o1", "o2", "o3", "o4", "o5", "auto"):
            sections = np.linspace(100, 400, n_points + 1)  # one click per section, as observers spread them
            t = rng.uniform(sections[:-1], sections[1:])
            t_med = t if same_positions else 150 + (t - 100) / 3  # a shorter stretch of the other edge
            noise = sd_px * (20 if obs == "auto" else 1)
            lat = np.column_stack([x0 + rng.normal(0, noise, n_points), t])
            med = np.column_stack([x0 + 290 + rng.normal(0, noise, n_points), t_med])
            write_edge_annotation(tmp_path / img / f"{obs}.csv", lat, med)
            lat_r, med_r = np.round(lat, 1), np.round(med, 1)  # as written
            rows.append({"image_id": img, "observer": obs, "spacing_mm": spacing,
                         "diameter_mm": edge_diameter(lat_r * spacing, med_r * spacing)[0]})
    per_image = pd.DataFrame(rows)
    table = edge_scatter(per_image, tmp_path, exclude_observers=["auto"], min_points_per_edge=MIN_EDGE_POINTS)
    round_trip(targets.EDGE_NOISE, table, tmp_path / "tables")  # its contract
    assert len(table) == 60 and (table["n_readings"] == 6).all() and (table["points_per_edge"] == n_points).all()
    assert pooled_edge_sd(table) == pytest.approx(sd_px * spacing, rel=0.12)
    gain = table["gain_ss"].mean()
    if same_positions:
        assert gain == pytest.approx(2.0 / n_points, rel=0.02)
    else:  # the naive 2 / n would overestimate the SD by sqrt(gain / (2 / n))
        assert gain > 1.3 * 2.0 / n_points
        naive = pooled_edge_sd(table.drop(columns="gain_ss"))
        assert naive > 1.1 * sd_px * spacing
    if n_points > 2:
        assert within_edge_sd(table) == pytest.approx(sd_px * spacing, rel=0.12)
    else:
        assert np.isnan(within_edge_sd(table))
    # the automatic reading's scatter would have inflated it
    assert pooled_edge_sd(edge_scatter(per_image, tmp_path, exclude_observers=[],
                                       min_points_per_edge=MIN_EDGE_POINTS)) > 2 * sd_px * spacing
    # images read by one observer only cannot show the noise
    with pytest.raises(Exception, match="two or more observers"):
        pooled_edge_sd(table.assign(diameter_dof=0))


def test_a_missing_annotation_of_a_reading_names_the_file(tmp_path):
    with pytest.raises(Exception, match="M9/main.csv"):
        edge_scatter(pd.DataFrame([{"image_id": "M9", "observer": "main", "spacing_mm": 0.1, "diameter_mm": 38.0}]),
                     tmp_path, exclude_observers=[], min_points_per_edge=MIN_EDGE_POINTS)


# ------------------------------------------------------------------------------ warm start


def test_warm_settings_windows_centre_on_the_default():
    s = geometry_settings(magnification_range_pct=(5.0, 20.0), magnification_step_pct=0.5)
    default = {"preop_fit": {"magnification_pct": 12.0}, "clavicle_fit": {"mutual_magnification": 1.013}}
    w = warm_settings(s, default, Window(2, 3, 2, True))
    assert w.magnification_range_pct == pytest.approx((10.5, 13.5))
    assert w.clavicle_ratio_range == pytest.approx((0.99, 1.03))
    shifted = warm_settings(s, default, Window(2, 3, 2, True), phase_pct=0.2)
    assert shifted.magnification_range_pct == pytest.approx((10.7, 13.7))
    # clipped to the configured range: the window keeps only the grid values inside it
    edge = warm_settings(s, {**default, "preop_fit": {"magnification_pct": 5.5}}, Window(2, 3, 2, False))
    assert edge.magnification_range_pct == pytest.approx((5.0, 7.0))


@pytest.fixture(scope="module")
def demo_shoulder(tmp_path_factory):
    from rtsa.demo.generate import generate_geometry
    from rtsa.geometry.pipeline import checked_sheet

    out = tmp_path_factory.mktemp("unc")
    generate_geometry({**project_config()["demo"]["geometry"], "only_shoulders": ["G02"], "anatomy": "analytic"}, 20191204, out)
    sheet = checked_sheet(out / "shoulders.tsv", plausibility=project_config()["plausibility"])
    return sheet.iloc[0].to_dict()


def _radiographs(row, settings):
    from rtsa.geometry.pipeline import load_radiograph

    kw = dict(geometry_run_kw()["radiograph_kw"], min_contour_points=settings.min_contour_points,
              segmentation_unit=settings.segmentation_unit)
    return (load_radiograph(row["preop_radiograph"], row["preop_segmentation"], postop=False, **kw),
            load_radiograph(row["postop_radiograph"], row["postop_segmentation"], postop=True, **kw))


SMALL = dict(rotation_increment_deg=10.0, magnification_range_pct=(5.0, 20.0), magnification_step_pct=1.0)


def test_warm_started_refit_of_the_unperturbed_input_returns_the_default(demo_shoulder):
    from rtsa.geometry.pipeline import run_shoulder
    from rtsa.uncertainty.refit import shoulder_uncertainty

    settings = geometry_settings(**SMALL)
    default, mesh = run_shoulder(demo_shoulder, ".", settings, **geometry_run_kw())
    # the refit is measure_shoulder: with every view and the configured scans it is the default exactly
    pre, post = _radiographs(demo_shoulder, settings)
    model = method.humerus_model(mesh, settings)
    same = refit(model, pre, post, side=demo_shoulder["side"], glenosphere=demo_shoulder["glenosphere"],
                 settings=settings, views=list(range(len(model.angles))))
    assert same["results"] == default["results"] and same["preop_fit"] == default["preop_fit"]
    assert same["postop_fit"] == default["postop_fit"] and same["clavicle_fit"] == default["clavicle_fit"]
    # a prebuilt model gives measure_shoulder's result exactly (the model is not built again)
    kw = dict(side=demo_shoulder["side"], glenosphere=demo_shoulder["glenosphere"], settings=settings)
    assert method.measure_shoulder(None, pre, post, model=model, **kw) == method.measure_shoulder(mesh, pre, post, **kw)
    out = shoulder_uncertainty(demo_shoulder, default, settings, noise=Noise(0.35, 0.05), window=Window(0, 2, 2, True),
                               draws=3, seed=5, components=COMPONENTS, level=0.95, **geometry_run_kw())
    check = out["warm_start"]
    assert check["same_views"] and check["magnification_preop_diff_pct"] == 0.0
    assert check["clavicle_ratio_diff"] < 1e-9
    assert check["max_output_diff_mm"] < 0.05, check
    # the perturbed draws move the outputs (a non-zero spread) and stay near the default
    assert out["draws_usable"] == 3
    for c in COMPONENTS:
        iv = out["intervals"][c]
        assert iv["hi"] > iv["lo"]
        assert abs(iv["median"] - out["default"][c]) < 3.0
    # reproducible: the same seed gives the same draws
    again = shoulder_uncertainty(demo_shoulder, default, settings, noise=Noise(0.35, 0.05), window=Window(0, 2, 2, True),
                                 draws=1, seed=5, components=COMPONENTS, level=0.95, **geometry_run_kw())
    assert again["draws"][0]["cor_medial_mm"] == out["draws"][0]["cor_medial_mm"]


def test_a_shoulder_whose_default_did_not_converge_is_skipped_with_its_reason():
    from rtsa.uncertainty.refit import shoulder_uncertainty

    default = {"converged": False, "not_converged": ["clavicle"], "results": {c: 0.0 for c in
               ["cor_medial_mm", "cor_inferior_mm", "prolongation_axial_mm", "prolongation_lateral_mm",
                "prolongation_total_mm", "change_medial_mm", "change_inferior_mm", "change_total_mm"]}}
    out = shoulder_uncertainty({"shoulder_id": "X"}, default, geometry_settings(), noise=Noise(0.3, 0.05),
                               window=Window(1, 1, 1, False), draws=2, seed=1, components=COMPONENTS, level=0.95,
                               **geometry_run_kw())
    assert "clavicle" in out["skipped"]


# ------------------------------------------------------------------------------ statistics across draws


def _cohort_and_results(n=24, shift=4.0, draw_sd=0.5, draws=30, seed=4):
    rng = np.random.default_rng(seed)
    sex = np.array(["F", "M"] * (n // 2))
    base = 15 + np.where(sex == "F", shift / 2, -shift / 2) + rng.normal(0, 2.0, n)
    cohort = pd.DataFrame({"shoulder_id": [f"S{i}" for i in range(n)], "sex": sex, "side": ["L", "R", "R"] * (n // 3),
                           "glenosphere": ["concentric"] * (n - 4) + ["eccentric"] * 4,
                           **{c: base if c == "prolongation_axial_mm" else rng.normal(10, 3, n) for c in COMPONENTS}})
    results = {}
    for i, sid in enumerate(cohort["shoulder_id"]):
        rows = [{"draw": d, "ok": True, "converged": d != 3,
                 **{c: cohort.loc[i, c] + rng.normal(0, draw_sd) for c in COMPONENTS}} for d in range(1, draws + 1)]
        results[sid] = {"draws": rows, "intervals": interval_table(rows, COMPONENTS, 0.95),
                        "draws_usable": draws - 1}
    return cohort, results


def test_per_draw_t_tests_reproduce_welch_on_each_draw():
    cohort, results = _cohort_and_results()
    draws = summary.draw_cohorts(cohort, results, COMPONENTS)
    assert len(draws) == 30 and draws[3]["prolongation_axial_mm"].isna().all()  # draw 3 never converged
    cfg = project_config()["cohort"]
    targets.STATISTICS.check(summary.draw_statistics(cohort, draws, cfg))  # its contract
    table = summary.draw_statistics(cohort, draws, cfg).set_index("name")
    ps = []
    for d, df in draws.items():
        f = df.loc[df.sex == "F", "prolongation_axial_mm"].dropna()
        m = df.loc[df.sex == "M", "prolongation_axial_mm"].dropna()
        if len(f) >= 2:
            ps.append(sps.ttest_ind(f, m, equal_var=False).pvalue)
    row = table.loc["welch_t_sex"]
    assert row["n_draws"] == 29
    assert row["median_p"] == pytest.approx(np.median(ps), rel=1e-6)
    assert row["fraction_significant"] == pytest.approx(np.mean(np.array(ps) < cfg["alpha"]))
    a = cohort.loc[cohort.sex == "F", "prolongation_axial_mm"]
    b = cohort.loc[cohort.sex == "M", "prolongation_axial_mm"]
    assert row["p_default"] == pytest.approx(sps.ttest_ind(a, b, equal_var=False).pvalue, rel=1e-6)
    # a strong effect stays significant in every draw; draws that barely move the values repeat the
    # default's verdict; draws as noisy as the cohort itself blur it
    strong = summary.draw_statistics(*_pair(shift=8.0), cfg).set_index("name").loc["welch_t_sex"]
    assert strong["fraction_significant"] == 1.0 and strong["significant_default"]
    for seed in (9, 10):
        still = summary.draw_statistics(*_pair(shift=0.0, seed=seed, draw_sd=1e-3), cfg).set_index("name")
        for r in still.itertuples():
            assert r.fraction_significant == float(r.significant_default)
    blurred = summary.draw_statistics(*_pair(shift=2.0, seed=12, draw_sd=3.0), cfg).set_index("name").loc["welch_t_sex"]
    assert 0.0 < blurred["fraction_significant"] < 1.0 and blurred["p_lo"] < blurred["median_p"] < blurred["p_hi"]


def _pair(**kw):
    cohort, results = _cohort_and_results(**kw)
    return cohort, summary.draw_cohorts(cohort, results, COMPONENTS)


def test_cohort_table_adds_intervals_and_refuses_a_missing_shoulder():
    cohort, results = _cohort_and_results(draws=10)
    table = summary.cohort_table(cohort, results, COMPONENTS, 0.95, coverage_factor_kind="welch_satterthwaite")
    assert list(table.columns) == list(cohort.columns) + summary.interval_columns(COMPONENTS)
    for c in COMPONENTS:
        assert (table[f"{c}_lo"] < table[f"{c}_hi"]).all() and (table[f"{c}_sd"] > 0).all()
        # without a method term the reported interval is the draws' percentile interval
        assert (table[f"{c}_lo"] == table[f"{c}_annotation_lo"]).all() and (table[f"{c}_method_sd"] == 0).all()
        assert table[f"{c}_nu_eff"].isna().all() and table[f"{c}_k"].isna().all()
    with pytest.raises(ValueError, match="coverage_factor"):
        summary.cohort_table(cohort, results, COMPONENTS, 0.95, coverage_factor_kind="student")
    del results["S0"]
    with pytest.raises(Exception, match="S0"):
        summary.cohort_table(cohort, results, COMPONENTS, 0.95, coverage_factor_kind="normal")


def test_interval_columns_with_the_method_term_widen_by_the_total_sd():
    cohort, results = _cohort_and_results(draws=10)  # 9 usable draws: 8 degrees of freedom
    method = {COMPONENTS[0]: 0.8}
    table = summary.cohort_table(cohort, results, COMPONENTS, 0.95, method, {COMPONENTS[0]: 5},
                                 coverage_factor_kind="normal")
    z = sps.norm.ppf(0.975)
    c = COMPONENTS[0]
    half = z * np.sqrt(table[f"{c}_sd"] ** 2 + 0.8 ** 2)
    assert np.allclose(table[f"{c}_lo"], cohort[c] - half) and np.allclose(table[f"{c}_hi"], cohort[c] + half)
    assert (table[f"{c}_method_sd"] == 0.8).all() and np.allclose(table[f"{c}_k"], z)
    # the GUM's coverage factor: Student t at the Welch-Satterthwaite degrees of freedom of the total SD
    ws = summary.cohort_table(cohort, results, COMPONENTS, 0.95, method, {COMPONENTS[0]: 5},
                              coverage_factor_kind="welch_satterthwaite")
    sd = ws[f"{c}_sd"].to_numpy(float)
    assert (ws["draws_usable"] == 9).all()
    nu = (sd ** 2 + 0.64) ** 2 / (sd ** 4 / 8 + 0.8 ** 4 / 5)
    assert np.allclose(ws[f"{c}_nu_eff"], nu) and ((nu >= 5) & (nu <= 13)).all()
    assert np.allclose(ws[f"{c}_k"], sps.t.ppf(0.975, nu))
    assert np.allclose(ws[f"{c}_hi"] - ws[f"{c}_lo"], 2 * sps.t.ppf(0.975, nu) * np.sqrt(sd ** 2 + 0.64))
    assert ((ws[f"{c}_hi"] - ws[f"{c}_lo"]) > (table[f"{c}_hi"] - table[f"{c}_lo"])).all()
    with pytest.raises(Exception, match="degrees of freedom"):  # no dof for a term: no t factor
        summary.cohort_table(cohort, results, COMPONENTS, 0.95, method, coverage_factor_kind="welch_satterthwaite")
    assert ((table[f"{c}_hi"] - table[f"{c}_lo"]) > (table[f"{c}_annotation_hi"] - table[f"{c}_annotation_lo"])).all()
    for other in COMPONENTS[1:]:  # a component without a term keeps its percentile interval
        assert (table[f"{other}_lo"] == table[f"{other}_annotation_lo"]).all()


def _virtual_surgery(values: dict, converged):
    n = len(converged)
    rows = [{"row": "patient", "label": chr(65 + i), "shoulder_id": f"G{i:02d}", "converged": converged[i],
             **{k: v[i] for k, v in values.items()}} for i in range(n)]
    rows += [{"row": "mean", "label": "MEAN", **{k: 99.0 for k in values}},
             {"row": "sd", "label": "SD", **{k: 99.0 for k in values}}]
    return pd.DataFrame(rows)


def test_method_error_is_the_rms_of_the_converged_virtual_surgeries(tmp_path):
    src = summary.METHOD_ERROR_SOURCE
    comps = list(src)
    vals = {src[c]: [0.3 * (k + 1), -0.5 * (k + 1), 0.2 * (k + 1), 7.0] for k, c in enumerate(comps)}
    vs = _virtual_surgery(vals, [True, True, True, False])  # the last did not converge: left out
    round_trip(targets.METHOD_ERROR, summary.method_error_table(vs, comps, "virtual_surgery"), tmp_path)  # its contract
    table = summary.method_error_table(vs, comps, "virtual_surgery").set_index("component")
    for k, c in enumerate(comps):
        v = np.array(vals[src[c]][:3])
        assert table.loc[c, "rms_mm"] == pytest.approx(np.sqrt(np.mean(v ** 2))) and table.loc[c, "n"] == 3
        assert table.loc[c, "dof"] == 3  # an RMS about the known zero: one degree of freedom per surgery
    none = summary.method_error_table(None, comps, "none")
    assert (none["rms_mm"] == 0).all() and none["dof"].isna().all()
    with pytest.raises(Exception, match="two or more"):
        summary.method_error_table(_virtual_surgery(vals, [True, False, False, False]), comps, "virtual_surgery")
    with pytest.raises(Exception, match="change_total_mm"):
        summary.method_error_table(vs, ["change_total_mm"], "virtual_surgery")
    with pytest.raises(ValueError, match="method_error"):
        summary.method_error_table(vs, comps, "truth")


# ------------------------------------------------------------------------------ coverage, known truth


def test_monte_carlo_intervals_cover_a_known_truth_at_their_nominal_rate():
    """A synthetic implant with known COR: edges clicked with noise, the COR from the edges'
    midlines (rtsa.geometry.implant) and its interval from re-perturbed clicks, as the stage does.
    Over 300 cases the 95 % intervals hold the truth in 0.95 +- 0.04 of them (3.2 binomial SD)."""
    rng = np.random.default_rng(11)
    sd, n_cases, n_draws = 0.3, 300, 80
    min_angle_deg = project_config()["geometry"]["min_axis_angle_deg"]
    rows = []
    for i in range(n_cases):
        cor = rng.uniform(-5, 5, 2)
        comp_d = np.array([np.sin(np.radians(rng.uniform(-5, 5))), -1.0])
        anch_d = np.array([1.0, np.tan(np.radians(rng.uniform(-10, 10)))])
        edges = []
        for d, half in ((comp_d / np.linalg.norm(comp_d), 18.3), (anch_d / np.linalg.norm(anch_d), 6.0)):
            nrm = np.array([-d[1], d[0]])
            t = np.linspace(8, 30, 5)
            for s in (1, -1):
                edges.append(cor + t[:, None] * d + (s * half + rng.normal(0, sd, 5))[:, None] * nrm)

        def estimate(e):
            return intersect(midline(e[0], e[1]), midline(e[2], e[3]), min_angle_deg=min_angle_deg)

        est = estimate(edges)
        draws = [dict(zip(("x", "y"), estimate([perturb_edge(e, sd, rng) for e in edges])), draw=k, ok=True,
                      converged=True) for k in range(n_draws)]
        iv = interval_table(draws, ["x", "y"], 0.95)
        rows.append({"shoulder_id": f"C{i}", "x": est[0], "y": est[1],
                     **{f"{c}_{k}": iv[c][k] for c in ("x", "y") for k in ("lo", "hi", "sd")},
                     "true_x": cor[0], "true_y": cor[1]})
    df = pd.DataFrame(rows).assign(draws_usable=n_draws)
    truth = pd.DataFrame({"shoulder_id": df["shoulder_id"], "x": df["true_x"], "y": df["true_y"]})
    cov = summary.coverage_table(df, truth, ["x", "y"], 0.95, coverage_factor_kind="welch_satterthwaite")
    targets.COVERAGE.check(cov)  # its contract
    for r in cov.itertuples():
        assert abs(r.coverage - 0.95) <= 0.04, cov
        assert r.ci_low <= r.coverage <= r.ci_high and r.n_shoulders == n_cases
    # an interval too narrow (half the noise) is caught as under-covering
    narrow = df.assign(**{f"{c}_{k}": df[c] + (df[f"{c}_{k}"] - df[c]) / 3 for c in ("x", "y") for k in ("lo", "hi")})
    low = summary.coverage_table(narrow, truth, ["x", "y"], 0.95, coverage_factor_kind="welch_satterthwaite")
    assert (low.loc[low.interval == "percentile", "coverage"] < 0.85).all()
    assert not low.loc[low.interval == "percentile", "nominal_in_ci"].any()


def test_method_error_from_the_sensitivity_spread_about_each_default():
    def long(values_by_patient, default_index=1, failed=()):
        rows = []
        for sid, vals in values_by_patient.items():
            for k, v in enumerate(vals):
                rows.append({"row": "grid", "shoulder_id": sid, "is_default": k == default_index,
                             "converged": (sid, k) not in failed, "cor_medial_mm": v})
        rows.append({"row": "mean", "shoulder_id": "", "is_default": False, "converged": True, "cor_medial_mm": 99.0})
        return pd.DataFrame(rows)

    rot = long({"G1": [10.0, 10.5, 11.5], "G2": [3.0, 2.0, 2.0]}, failed={("G2", 0)})  # G2's first cell failed
    nodes = long({"G1": [5.0, 5.0, 5.3]}, default_index=0)
    got = summary.sensitivity_method_error({"rotation": rot, "nodes": nodes}, ["cor_medial_mm"]).iloc[0]
    ms_rot = np.mean(np.square([-0.5, 1.0, 0.0]))  # deviations from each patient's default, converged only
    ms_nodes = np.mean(np.square([0.0, 0.3]))
    assert got["rms_mm"] == pytest.approx(np.sqrt(ms_rot + ms_nodes)) and got["n"] == 5
    # one degree of freedom per patient and analysis (rotation: G1 and G2, nodes: G1), by Welch-Satterthwaite
    assert got["dof"] == pytest.approx((ms_rot + ms_nodes) ** 2 / (ms_rot ** 2 / 2 + ms_nodes ** 2 / 1))
    with pytest.raises(Exception, match="no column"):
        summary.sensitivity_method_error({"rotation": rot}, ["cor_inferior_mm"])
    with pytest.raises(Exception, match="converged default"):
        summary.sensitivity_method_error({"rotation": long({"G1": [1.0, 2.0]}, failed={("G1", 1)})}, ["cor_medial_mm"])


def test_coverage_tolerance_is_the_binomial_ci_of_the_cohort():
    """The tolerance of the demo's coverage: the nominal 0.95 must lie in the Clopper-Pearson 95 %
    interval of k covered of n shoulders (with 32 shoulders: 28 / 32 passes, 27 / 32 fails)."""
    assert summary.coverage_check(32, 32, 0.95, 0.95) and summary.coverage_check(28, 32, 0.95, 0.95)
    assert not summary.coverage_check(27, 32, 0.95, 0.95) and not summary.coverage_check(13, 32, 0.95, 0.95)
    ks = [k for k in range(33) if summary.coverage_check(k, 32, 0.95, 0.95)]
    assert ks == list(range(28, 33))


# ------------------------------------------------------------------------------ coverage factor (GUM G.4)


def test_coverage_factor_is_the_t_quantile_at_the_degrees_of_freedom():
    # t_0.975 of the printed tables (JCGM 100:2008, Table G.2): nu 1, 5, 10, 30, inf
    for nu, t in ((1, 12.706), (5, 2.571), (10, 2.228), (30, 2.042), (np.inf, 1.960)):
        assert summary.coverage_factor(nu, 0.95, "welch_satterthwaite") == pytest.approx(t, abs=5e-4)
    assert summary.coverage_factor(5, 0.99, "welch_satterthwaite") == pytest.approx(4.032, abs=5e-4)
    got = summary.coverage_factor(np.array([4.0, 8.0, 0.0]), 0.95, "welch_satterthwaite")
    assert got[:2] == pytest.approx([2.776, 2.306], abs=5e-4) and np.isnan(got[2])  # no dof: no factor
    assert summary.coverage_factor(np.array([3.0, 100.0]), 0.95, "normal") == pytest.approx([1.959964, 1.959964], abs=1e-6)
    with pytest.raises(ValueError, match="coverage_factor"):
        summary.coverage_factor(5, 0.95, "t")


def test_welch_satterthwaite_effective_degrees_of_freedom():
    ws = summary.welch_satterthwaite
    assert ws([1.0, 1.0], [4, 4]) == pytest.approx(8.0)  # two equal terms: the dof add up
    assert ws([0.7], [5]) == pytest.approx(5.0)
    assert ws([0.4, 0.8], [19, 5]) == pytest.approx(0.8 ** 2 / (0.4 ** 4 / 19 + 0.8 ** 4 / 5), rel=1e-12)
    assert ws([0.4, 0.8], [19, 5]) == pytest.approx(7.686, abs=1e-3)  # worked by hand
    assert ws([0.0, 0.8], [4, 5]) == pytest.approx(5.0)  # a zero term drops out
    assert ws([0.3, 0.8], [np.inf, 5]) > 5.0  # an exactly known term only adds dof
    assert np.isnan(ws([0.0, 0.0], [4, 5]))
    rng = np.random.default_rng(0)
    u, nu = rng.uniform(0.01, 2, (3, 200)), rng.integers(1, 40, (3, 200)).astype(float)
    got = ws(list(u), list(nu))
    assert got.shape == (200,) and (got >= nu.min(axis=0) - 1e-9).all() and (got <= nu.sum(axis=0) + 1e-9).all()
    with pytest.raises(ValueError, match="degrees of freedom"):
        ws([1.0, 1.0], [4])


def test_the_t_interval_holds_the_nominal_rate_where_z_under_covers():
    """200 synthetic studies of 32 shoulders, as the demo is built: each shoulder's value carries an
    annotation error (SD 0.4 mm, which 5 draws resample: SD_draws with 4 dof) and a method error
    (SD 0.8 mm), whose SD each study estimates as the RMS of 5 virtual surgeries (5 dof). The
    interval value +- k sqrt(SD_draws^2 + SD_method^2) with the GUM's k = t(nu_eff) holds the true
    value at the nominal 0.95 (Welch-Satterthwaite is an approximation: 0.95 +- 0.015); with the
    normal quantile it under-covers (below 0.93; about 0.915)."""
    rng = np.random.default_rng(16)
    studies, n, draws, s_d, s_m, n_vs = 200, 32, 5, 0.4, 0.8, 5
    cov = {"welch_satterthwaite": [0, 0, []], "normal": [0, 0, []]}
    for _ in range(studies):
        truth = rng.uniform(0, 20, n)
        est = truth + rng.normal(0, s_d, n) + rng.normal(0, s_m, n)
        sd = (est[:, None] + rng.normal(0, s_d, (n, draws))).std(axis=1, ddof=1)
        rms = float(np.sqrt(np.mean(rng.normal(0, s_m, n_vs) ** 2)))
        ids = [f"C{i}" for i in range(n)]
        results = {i: {"intervals": {"x": {"lo": np.nan, "hi": np.nan, "sd": sd[k]}}, "draws_usable": draws}
                   for k, i in enumerate(ids)}
        cohort = pd.DataFrame({"shoulder_id": ids, "x": est})
        true = pd.DataFrame({"shoulder_id": ids, "x": truth})
        for kind, acc in cov.items():
            table = summary.cohort_table(cohort, results, ["x"], 0.95, {"x": rms}, {"x": n_vs}, coverage_factor_kind=kind)
            row = summary.coverage_table(table, true, ["x"], 0.95, coverage_factor_kind=kind).set_index("interval")
            acc[0] += int(row.loc["normal_with_method", "covered"])
            acc[1] += int(row.loc["normal_with_method", "n_shoulders"])
            acc[2].append(row.loc["normal_with_method", "k"])
    rate = {kind: acc[0] / acc[1] for kind, acc in cov.items()}
    assert abs(rate["welch_satterthwaite"] - 0.95) < 0.015, rate
    assert rate["normal"] < 0.93, rate
    assert np.median(cov["welch_satterthwaite"][2]) > 2.2 and np.allclose(cov["normal"][2], 1.95996, atol=1e-4)


def test_the_method_term_restores_coverage_that_the_annotation_noise_alone_misses():
    """Synthetic shoulders whose measurement has, besides the click noise the draws resample, a
    method error (N(0.3, 0.6) mm) the draws cannot see: the annotation-only intervals cover well
    below 0.95; with the method term the RMS of 'virtual surgeries' that carry the same method
    error (estimated without the truth), coverage is consistent with 0.95 (binomial CI)."""
    rng = np.random.default_rng(5)
    n, draws, click_sd, bias, spread = 400, 40, 0.3, 0.3, 0.6
    truth = rng.uniform(0, 20, n)
    est = truth + rng.normal(0, click_sd, n) + rng.normal(bias, spread, n)
    rows = []
    for i in range(n):
        d = [{"draw": k, "ok": True, "converged": True, "x": est[i] + rng.normal(0, click_sd)} for k in range(draws)]
        rows.append(d)
    results = {f"C{i}": {"draws": rows[i], "intervals": interval_table(rows[i], ["x"], 0.95),
                         "draws_usable": draws} for i in range(n)}
    cohort = pd.DataFrame({"shoulder_id": [f"C{i}" for i in range(n)], "x": est})
    vs = pd.DataFrame({"row": "patient", "converged": True, "medial_shift_mm": rng.normal(bias, spread, 12)})
    rms = float(summary.method_error_table(vs, ["cor_medial_mm"], "virtual_surgery")["rms_mm"].iloc[0])
    assert rms == pytest.approx(np.sqrt(np.mean(vs["medial_shift_mm"] ** 2)))
    table = summary.cohort_table(cohort, results, ["x"], 0.95, {"x": rms}, {"x": 12},
                                 coverage_factor_kind="welch_satterthwaite")
    cov = summary.coverage_table(table, pd.DataFrame({"shoulder_id": cohort["shoulder_id"], "x": truth}), ["x"], 0.95,
                                 coverage_factor_kind="welch_satterthwaite")
    cov = cov.set_index("interval")
    assert set(cov.index) == {"percentile", "normal", "normal_with_method", "normal_with_method_z"}
    assert cov.loc["percentile", "coverage"] < 0.85 and not cov.loc["percentile", "nominal_in_ci"]
    with_m = cov.loc["normal_with_method"]
    assert summary.coverage_check(int(with_m["covered"]), int(with_m["n_shoulders"]), 0.95, 0.99), cov
    assert with_m["method_sd_mm"] == pytest.approx(rms)


def test_binomial_ci_is_clopper_pearson():
    lo, hi = summary.binomial_ci(30, 32, 0.95)
    assert lo == pytest.approx(sps.beta.ppf(0.025, 30, 3)) and hi == pytest.approx(sps.beta.ppf(0.975, 31, 2))


# ------------------------------------------------------------------------------ workflow wiring


def _rule_inputs(config: dict, tmp_path) -> dict[str, list[str]]:
    """The parsed workflow's rules (no DAG) -> their input files, for ``config``."""
    from snakemake.api import SnakemakeApi
    from snakemake.settings.types import OutputSettings, ResourceSettings

    wd = copy_workflow(tmp_path, config)
    with SnakemakeApi(OutputSettings(enable_file_logging=False)) as api:
        wf = api.workflow(ResourceSettings(cores=1), snakefile=wd / "Snakefile", workdir=wd)
        rules = {r.name: r for r in wf._workflow.rules}
        out = {name: [str(f) for f in rules[name].input] for name in ("all", "report", "uncertainty")}
        out["_rules"] = sorted(rules)
        out["_per_shoulder"] = [str(f) for f in rules["uncertainty_shoulder"].output]
        out["_log"] = [str(f) for f in rules["uncertainty_shoulder"].log]
        out["_benchmark"] = str(rules["uncertainty_shoulder"].benchmark)
    return out


@pytest.mark.parametrize("in_document", [False, True])
def test_uncertainty_is_on_demand_unless_in_document(in_document, tmp_path):
    from rtsa.figures.registry import figures
    from rtsa.uncertainty import targets

    cfg = load_config()
    cfg["uncertainty"]["in_document"] = in_document
    got = _rule_inputs(cfg, tmp_path / "wf")
    mine = set(targets.outputs(cfg)) | {figure_file("fig110_uncertainty_intervals")}
    assert mine <= set(got["uncertainty"])  # the target collects everything either way
    assert {"uncertainty_shoulder", "uncertainty_cohort", "uncertainty_edge_noise", "uncertainty_validation",
            "figures_uncertainty"} <= set(got["_rules"])
    (out,) = got["_per_shoulder"]  # one job per shoulder
    # beside the shoulder's geometry.json, which the geometry stage writes without it
    assert out.startswith(f"{geometry_targets.DIR}/{{shoulder") and out.endswith("}/uncertainty.json")
    assert targets.METHOD_ERROR in got["uncertainty"]
    assert got["_log"] and got["_benchmark"].startswith("benchmarks/uncertainty/")
    assert (mine <= set(got["all"])) is in_document and (mine & set(got["all"]) == set()) is not in_document
    assert (mine <= set(got["report"])) is in_document
    fig = next(f for f in figures(cfg) if f.number == 110)
    assert fig.stage == "uncertainty" and fig.enabled is in_document


@pytest.mark.parametrize("in_document", [False, True])
def test_the_document_has_the_uncertainty_chapter_only_when_enabled(in_document, tmp_path):
    import yaml

    from conftest import ROOT
    from rtsa.report.build import collect_provenance
    from rtsa.report.document import build_html

    cfg = load_config()
    cfg["uncertainty"]["in_document"] = in_document
    spec = yaml.safe_load((ROOT / "workflow/report/dissertation.yaml").read_text())
    spec = {**spec, "chapters": [c for c in spec["chapters"] if c["id"] == "uncertainty"]}
    assert spec["chapters"], "dissertation.yaml has no uncertainty chapter"
    page = build_html(spec, cfg, root=tmp_path, report_dir=ROOT / "workflow/report", schema_dir=ROOT / "config/schema",
                      provenance=collect_provenance({"a": 1}, root=tmp_path, raw_inputs=[], depth=2))
    assert ("measurement uncertainty" in page.lower()) is in_document


def test_the_config_section_is_complete():
    cfg = load_config()["uncertainty"]
    assert cfg["in_document"] is False  # on demand by default
    assert project_config()["cohort"]["outcome"] in cfg["components"]
    assert dataclasses.fields(Window) and cfg["contour_noise_mm"] > 0
    assert cfg["coverage_factor"] in summary.COVERAGE_FACTORS
