"""The demo magnification study is calibrated to thesis 4.1 / 5.1 and deterministic."""

from __future__ import annotations

import hashlib

import numpy as np
import pandas as pd
import pytest

from conftest import spacing_kw
from rtsa.demo.cohort import draw_magnification_cohort
from rtsa.demo.generate import generate_magnification
from rtsa.io.dicom import read_radiograph


def _cohort(cfg, seed):
    return draw_magnification_cohort(cfg, np.random.default_rng([seed, 1]))


def test_calibration_to_published_cohort(repo_config):
    cfg = repo_config["demo"]["magnification"]
    cohort = _cohort(cfg, repo_config["demo"]["seed"])
    assert len(cohort) == 98
    inc = cohort[cohort.status == "included"]
    assert len(inc) == 94
    assert (cohort.status == "rotation").sum() == 3 and (cohort.status == "missing_spacing").sum() == 1
    assert (inc.sex == "F").sum() == 62 and (inc.sex == "M").sum() == 32
    assert inc.age.mean() == pytest.approx(69.4, abs=0.2)
    assert inc.age.std() == pytest.approx(8.7, abs=0.2)
    assert inc.age.min() >= 38 and inc.age.max() <= 85
    assert inc.true_magnification_pct.mean() == pytest.approx(11.91, abs=1e-6)
    assert inc.true_magnification_pct.std() == pytest.approx(3.24, abs=1e-6)
    assert inc.true_magnification_pct.between(4.0, 22.0).all()


def test_seed_changes_draw_and_same_seed_repeats(repo_config):
    cfg = repo_config["demo"]["magnification"]
    a, b = _cohort(cfg, 1), _cohort(cfg, 1)
    pd.testing.assert_frame_equal(a, b)
    assert not np.allclose(a.true_magnification_pct, _cohort(cfg, 2).true_magnification_pct)


def test_generated_files_are_byte_identical_for_one_seed(tmp_path, repo_config):
    cfg = dict(repo_config["demo"]["magnification"], n_images=10, n_independent_images=3)
    sd = repo_config["demo"]["geometry"]["edge_click_sd_mm"]
    out_a = generate_magnification(cfg, 7, tmp_path / "a", edge_click_sd_mm=sd)
    generate_magnification(cfg, 7, tmp_path / "b", edge_click_sd_mm=sd)

    def digest(folder):
        return {p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
                for p in sorted(folder.rglob("*")) if p.is_file()}

    assert digest(tmp_path / "a") == digest(tmp_path / "b")
    sheet = pd.read_csv(out_a["sheet"], sep="\t")
    assert list(sheet.columns[:7]) == ["image_id", "patient_id", "sex", "age", "height_cm", "weight_kg", "file"]
    truth = pd.read_csv(out_a["ground_truth"], sep="\t")
    ok = truth[truth.status != "missing_spacing"].image_id.iloc[0]
    rg = read_radiograph(tmp_path / "a" / sheet.set_index("image_id").loc[ok, "file"], **spacing_kw(), with_pixels=True)
    assert rg.pixels.shape == (cfg["rows"], cfg["columns"])
    assert rg.spacing_mm == (0.136, 0.136)
    # the implant band is the brightest structure of the image
    assert rg.pixels.max() > np.percentile(rg.pixels, 50) + 500
