"""The centring sensitivity (rtsa.verification.centring, docs/verification.md "Centring"): the demo
generator's fixed centring override, the summary table, and one demo shoulder run end to end."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
from conftest import MSK_DIR, MSK_MODEL, PUBLISHED_MAGNIFICATION_RANGE_PCT, geometry_run, project_config, round_trip

from rtsa.demo import films
from rtsa.demo.generate import generate_geometry
from rtsa.verification import centring


def _cfg(**override):
    return {**project_config()["demo"]["geometry"], **override}


def _poses():
    return SimpleNamespace(mpre=12.0, mpost=14.0, gamma_post=2.0, t_pre=np.array([120.0, -150.0]),
                           t_post=np.array([118.0, -152.0]))


def test_fixed_centring_replaces_the_draw_and_keeps_the_stream():
    drawn = films.draw_films(_cfg(projection="point_source"), np.random.default_rng(5), "R", _poses())
    fixed = films.draw_films(_cfg(projection="point_source", centring_fixed_mm=[[0.0, 0.0], [30.0, -5.0]]),
                             np.random.default_rng(5), "R", _poses())
    zero = films.draw_films(_cfg(projection="point_source", centring_fixed_mm=[[0.0, 0.0], [0.0, 0.0]]),
                            np.random.default_rng(5), "R", _poses())
    for a, b in zip(drawn, fixed):
        assert a.sid == b.sid and a.sod == b.sod  # the other draws stay the same
    # the offsets differ from the nominal aim by exactly the fixed errors
    assert np.allclose(fixed[0].offset, zero[0].offset)
    assert np.allclose(fixed[1].offset - zero[1].offset, [30.0, -5.0])
    assert not np.allclose(drawn[1].offset, zero[1].offset)  # a drawn error is not zero
    with pytest.raises(ValueError, match="centring_fixed_mm"):
        films.draw_films(_cfg(projection="point_source", centring_fixed_mm=[1.0, 2.0]), np.random.default_rng(5),
                         "R", _poses())


def test_film_cfg_directions():
    base = _cfg()
    assert centring.film_cfg(base, "G01", None, [1, 0])["projection"] == "orthographic"
    c = centring.film_cfg(base, "G01", 20.0, [3.0, 4.0])
    assert c["projection"] == "point_source" and c["only_shoulders"] == ["G01"]
    assert np.allclose(c["centring_fixed_mm"], [[0, 0], [12.0, 16.0]])
    with pytest.raises(ValueError, match="centring_direction"):
        centring.film_cfg(base, "G01", 20.0, [0.0, 0.0])


def test_summary_has_one_row_per_version_and_skips_unconverged():
    rows = []
    for sid, scale in (("G01", 1.0), ("G02", -2.0)):
        rows.append({"shoulder_id": sid, "projection": "orthographic", "centring_mm": 0.0, "converged": True})
        for v in (0.0, 20.0, 60.0):
            rows.append({"shoulder_id": sid, "projection": "point_source", "centring_mm": v,
                         "converged": not (sid == "G02" and v == 60.0)})
    long = pd.DataFrame(rows)
    for c in centring.COMPONENTS:
        long[f"{c}_error"] = [0.1 * (1 + i) * (1 if s == "G01" else -2) for i, s in enumerate(long.shoulder_id)]
    t = centring.summary_table(long)
    assert list(t.projection) == ["orthographic", "point_source", "point_source", "point_source"]
    assert list(t.centring_mm) == [0.0, 0.0, 20.0, 60.0]
    assert list(t.n_converged) == [2, 2, 2, 1]
    e = long.loc[(long.centring_mm == 60.0) & long.converged, "cor_medial_mm_error"]
    assert t.iloc[-1]["cor_medial_mm_mean_abs_error"] == pytest.approx(e.abs().mean())
    ref = long.loc[long.projection == "orthographic", "cor_medial_mm_error"]
    assert t.iloc[0]["cor_medial_mm_mean_error"] == pytest.approx(ref.mean())
    assert set(t.parallax) == {"none"}  # a table made before the correction has only the uncorrected rows


def test_summary_and_growth_with_the_correction():
    rows = []
    for sid, slope in (("G01", 0.05), ("G02", 0.03)):
        rows.append({"shoulder_id": sid, "projection": "orthographic", "parallax": "none", "centring_mm": 0.0,
                     "converged": True, **{f"{c}_error": 0.2 for c in centring.COMPONENTS}})
        for v in (0.0, 20.0, 60.0):
            for p, k in (("none", 1.0), ("corrected", 0.25)):
                rows.append({"shoulder_id": sid, "projection": "point_source", "parallax": p, "centring_mm": v,
                             "converged": True, **{f"{c}_error": 0.2 + k * slope * v for c in centring.COMPONENTS}})
    long = pd.DataFrame(rows)
    t = centring.summary_table(long)
    assert list(zip(t.parallax, t.centring_mm)) == [("none", 0.0), ("none", 0.0), ("none", 20.0), ("none", 60.0),
                                                   ("corrected", 0.0), ("corrected", 20.0), ("corrected", 60.0)]
    g = centring.growth_table(long).set_index("parallax")
    assert g.loc["none", "cor_medial_mm_slope_mean"] == pytest.approx(0.04)
    assert g.loc["corrected", "cor_medial_mm_slope_mean"] == pytest.approx(0.01)
    assert g.loc["none", "cor_medial_mm_slope_min"] == pytest.approx(0.03)
    assert g.loc["none", "cor_medial_mm_slope_max"] == pytest.approx(0.05)


def test_one_demo_shoulder_at_two_centrings(tmp_path):
    cfg = project_config()
    run = geometry_run(magnification_range_pct=list(PUBLISHED_MAGNIFICATION_RANGE_PCT))
    df = centring.shoulder_rows(cfg["demo"]["geometry"], cfg["demo"]["seed"], "G02", [0.0, 60.0], [1.0, 0.0], run,
                                generate=generate_geometry, model_dir=str(MSK_DIR), model_file=MSK_MODEL.name, workdir=tmp_path,
                                clavicle_depth_mm=20.0)
    assert list(df.projection) == ["orthographic"] + ["point_source"] * 6
    assert list(df.parallax) == ["none"] + ["none", "corrected", "true_depth"] * 2
    assert list(df.centring_mm) == [0.0] * 4 + [60.0] * 3
    for c in centring.COMPONENTS:
        # the same shoulder (true change) in every version, a finite error in each
        assert df[f"{c}_true"].nunique() == 1
        assert all(math.isfinite(x) for x in df[f"{c}_error"])
    # moving the postoperative film's centring changes what the method measures
    none = df[df.parallax == "none"][[f"{c}_error" for c in centring.COMPONENTS]].to_numpy()
    assert np.abs(none[2] - none[1]).max() > 0.05
    # the corrected rows used the configured and the true depth, with factors < 1 (the clavicle
    # is anterior of the joint) and a one-iteration residual far below the correction itself
    cor = df[df.parallax != "none"]
    assert list(cor.clavicle_depth_mm[cor.parallax == "corrected"].unique()) == [20.0]
    true = cor[cor.parallax == "true_depth"]
    assert (true.clavicle_depth_mm == true.clavicle_true_depth_mm).all() and (true.clavicle_depth_mm > 20.0).all()
    assert ((cor.factor_preop < 1) & (cor.factor_postop < 1)).all()
    assert (cor.factor_residual_max < 0.1 * (1 - cor.factor_postop)).all()
    t = centring.growth_table(df)
    assert list(t.parallax) == ["none", "corrected", "true_depth"] and (t.n_shoulders == 1).all()
    assert not list(tmp_path.iterdir())  # the regenerated films are removed
    from rtsa.verification import targets

    round_trip(targets.CENTRING_SHOULDER, df, tmp_path / "tables")  # the tables' contracts
    round_trip(targets.CENTRING_TABLE, centring.summary_table(df), tmp_path / "tables")
