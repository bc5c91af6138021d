"""The demo magnification study is calibrated to thesis 4.1 / 5.1 and deterministic."""

from __future__ import annotations

import hashlib

import numpy as np
import pandas as pd
import pytest

from conftest import MIN_EDGE_POINTS, spacing_kw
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


# the films the tests write (the default cohort, ``only_images``): the three unreadable on purpose,
# the file without pixel spacing, and readable ones with both photometric interpretations, the
# lowest and highest dose, every overlap, enhancement, field of view and encoding
FILMS = ["R002", "R010", "R013", "R024", "R028", "R037", "R040", "R079"]
UNREADABLE = {"R028": "motion_blur", "R037": "off_film", "R079": "dense_bone", "R010": "no_spacing"}


@pytest.fixture(scope="module")
def films(tmp_path_factory):
    from conftest import load_config

    cfg = load_config()
    m = dict(cfg["demo"]["magnification"], only_images=FILMS)
    out = tmp_path_factory.mktemp("films")
    paths = generate_magnification(m, cfg["demo"]["seed"], out, edge_click_sd_mm=cfg["demo"]["geometry"]["edge_click_sd_mm"])
    return out, paths, cfg


def _digest(folder, names):
    return {n: hashlib.sha256((folder / n).read_bytes()).hexdigest() for n in names}


def test_generated_files_are_byte_identical_for_one_seed(films, tmp_path):
    out, _, cfg = films
    m = dict(cfg["demo"]["magnification"], only_images=["R002", "R024"])
    generate_magnification(m, cfg["demo"]["seed"], tmp_path, edge_click_sd_mm=cfg["demo"]["geometry"]["edge_click_sd_mm"])
    names = ["dicom/R002.dcm", "dicom/R024.dcm", "annotations/R002/main.csv", "annotations/R024/main.csv"]
    assert _digest(tmp_path, names) == _digest(out, names)
    sheet = pd.read_csv(tmp_path / "radiographs.tsv", sep="\t")
    assert list(sheet.columns[:7]) == ["image_id", "patient_id", "sex", "age", "height_cm", "weight_kg", "file"]
    assert list(sheet.image_id) == ["R002", "R024"]


def test_the_films_are_whole_clinical_films_in_the_encodings_pacs_write(films):
    import pydicom

    from rtsa.demo.writers import ENCODINGS

    out, paths, cfg = films
    m = cfg["demo"]["magnification"]
    truth = pd.read_csv(paths["ground_truth"], sep="\t", keep_default_na=False).set_index("image_id")
    assert sorted(truth.index) == FILMS
    for iid, t in truth.iterrows():
        ds = pydicom.dcmread(out / "dicom" / f"{iid}.dcm")
        assert ds.file_meta.TransferSyntaxUID == ENCODINGS[t.encoding]
        assert ds.PhotometricInterpretation == t.photometric
        assert (ds.Rows, ds.Columns) == (t.rows, t.columns)
        if t.field == "cropped":
            assert ds.Rows < m["rows"] and ds.Columns < m["columns"]
        else:
            assert (ds.Rows, ds.Columns) == (m["rows"], m["columns"])  # the device's whole detector
        assert ("PixelSpacing" in ds) == (iid != "R010") and "StudyTime" not in ds
        assert 30.0 <= t.body_height_mm <= 38.0 and t.glenosphere_mm in (36, 40, 44)
    assert set(truth.encoding) == set(ENCODINGS) and set(truth.photometric) == {"MONOCHROME1", "MONOCHROME2"}
    assert {k: v for k, v in truth.unreadable_kind.items() if v} == UNREADABLE
    assert not truth.loc[list(UNREADABLE), "readable"].any() and truth.drop(index=list(UNREADABLE)).readable.all()
    # the presentation pixels: the implant is the densest thing on the film, whatever the photometric
    rg = read_radiograph(out / "dicom" / "R040.dcm", **spacing_kw(), with_pixels=True)
    assert rg.spacing_mm == (0.136, 0.136)
    x, y = int(truth.loc["R040", "body_centre_x_px"]), int(truth.loc["R040", "body_centre_y_px"])
    assert np.median(rg.pixels[y - 20:y + 20, x - 20:x + 20]) > np.percentile(rg.pixels, 95)


def test_the_clicks_are_the_earlier_demos_moved_by_whole_pixels(films):
    """The observers' clicks are those of the earlier 512 x 512 demo (the same draws of stream 1,
    the same stretch about the same point), moved by whole pixels to the body on the whole film:
    the manual readings do not change, but on the off-film film (R037), whose clicks lie on the
    body's visible stretch."""
    from rtsa.demo.clicks import click_edges
    from rtsa.demo.implant import HUMERAL_BODY_DIAMETER_MM
    from rtsa.magnification.annotations import read_edge_annotation

    out, _, cfg = films
    m, seed = cfg["demo"]["magnification"], cfg["demo"]["seed"]
    noise = cfg["demo"]["geometry"]["edge_click_sd_mm"] / m["pixel_spacing_mm"]
    rng = np.random.default_rng([seed, 1])
    cohort = draw_magnification_cohort(m, rng)
    included = cohort.loc[cohort.status == "included", "image_id"].to_numpy()
    independent = set(rng.choice(included, min(m["n_independent_images"], len(included)), replace=False))
    checked = 0
    for row in cohort.itertuples(index=False):  # the earlier generator's draws, in its order
        width = (1 + row.true_magnification_pct / 100) * HUMERAL_BODY_DIAMETER_MM / m["pixel_spacing_mm"]
        angle = np.radians(rng.uniform(-20, 20))
        centre = (512 / 2 + rng.uniform(-0.05, 0.05) * 512, 512 / 2 + rng.uniform(-0.05, 0.05) * 512)
        rng.integers(0, 4 * 365), rng.choice(["L", "R"])
        for obs in ["main"] + ([f"ind{k + 1}" for k in range(m["n_independent_observers"])] if row.image_id in independent else []):
            lat, med = click_edges(rng, width, angle, centre, 0.4 * 512, noise)
            if row.image_id not in FILMS or row.image_id == "R037":
                continue
            ann = read_edge_annotation(out / "annotations" / row.image_id / f"{obs}.csv", MIN_EDGE_POINTS)
            got, old = np.vstack([ann.lateral_px, ann.medial_px]), np.vstack([lat, med])
            shift = np.round(got[0] - old[0])
            assert np.allclose(got, np.round(old + shift, 1), atol=1e-6), row.image_id
            checked += 1
    assert checked >= len(FILMS) - 1


def test_the_reader_reads_the_readable_films_and_refuses_the_others_with_a_reason(films, tmp_path):
    from conftest import project_config
    from rtsa.magnification import AutoreadSettings, autoread_study

    out, paths, _ = films
    mag = project_config()["magnification"]
    table = autoread_study(paths["sheet"], out, tmp_path, AutoreadSettings.from_config(mag), observer="auto",
                           spacing_tag=mag["spacing_tag"], spacing_fallback=mag["spacing_fallback"],
                           device_correction=mag["device_correction"]).set_index("image_id")
    truth = pd.read_csv(paths["ground_truth"], sep="\t", keep_default_na=False).set_index("image_id")
    for iid, row in table.iterrows():
        if iid in UNREADABLE:
            assert row.status == "refused" and row.reason, iid
        else:
            assert row.status == "read", (iid, row.reason)
            measured = (row.diameter_px * 0.136 / 36.6 - 1) * 100
            assert measured == pytest.approx(truth.loc[iid, "true_magnification_pct"], abs=0.3), iid
    assert "missing DICOM tag" in table.loc["R010", "reason"]
    assert "no humeral body found" in table.loc["R037", "reason"]
