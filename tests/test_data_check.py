"""The data check (target `check`, rtsa.report.check): small studies made bad on purpose, copied from
studies/template, and the rows of the check's table that must name each problem."""

from __future__ import annotations

import os
import shutil
import subprocess

import pandas as pd
import pydicom
import pytest
import yaml

from conftest import ROOT, SNAKEMAKE, load_config
from rtsa.report import targets
from rtsa.report.check import check_inputs, check_params, check_summary

TEMPLATE = ROOT / "studies" / "template"


@pytest.fixture
def study(tmp_path, monkeypatch):
    """A copy of the template study, the working directory (as with `snakemake --directory`)."""
    folder = tmp_path / "study"
    shutil.copytree(TEMPLATE, folder, ignore=shutil.ignore_patterns("results", "logs", "benchmarks", ".snakemake"))
    monkeypatch.chdir(folder)
    return folder


def _config(**sections) -> dict:
    cfg = load_config()
    cfg["study"]["active"] = True
    overlay = yaml.safe_load((TEMPLATE / "study.yaml").read_text())
    for name, values in {**overlay, **sections}.items():
        for key, value in values.items():
            if isinstance(value, dict):
                cfg[name][key].update(value)
            else:
                cfg[name][key] = value
    return cfg


def _check(cfg) -> pd.DataFrame:
    mag = geo = None
    if cfg["data"]["magnification"]["sheet"]:
        mag = {"sheet": "radiographs.tsv", "images_root": ".", "annotations": "annotations"}
    if cfg["data"]["geometry"]["sheet"]:
        geo = {"sheet": "shoulders.tsv", "root": "."}
    return check_inputs(check_params(cfg), magnification=mag, geometry=geo)


def _row(table, stage, item, check) -> pd.Series:
    rows = table[(table["stage"] == stage) & (table["item"] == item) & (table["check"] == check)]
    assert len(rows) == 1, f"{stage} {item} {check}: {len(rows)} rows\n{table.to_string()}"
    return rows.iloc[0]


def test_the_template_study_passes_with_the_one_observer_icc_not_computable(study, tmp_path):
    table = _check(_config())
    targets.CHECK.under(tmp_path).write(table)  # the contract holds
    assert set(table["status"]) <= {"ok", "info", "problem"}
    icc = _row(table, "magnification", "stage", "icc")
    assert icc["status"] == "problem" and "not computable: fewer than two observers" in icc["detail"]
    assert _row(table, "geometry", "stage", "shoulders")["value"] == "4 included"
    assert _row(table, "verification", "stage", "draw")["status"] == "ok"
    assert _row(table, "msk", "stage", "data")["value"] == "absent"
    assert _row(table, "sensitivity", "stage", "data")["detail"] == "no analyses (sensitivity.analyses is empty)"
    for image in pd.read_csv("radiographs.tsv", sep="\t")["image_id"]:  # every input listed
        assert _row(table, "magnification", image, "pixel_spacing")["status"] == "ok"
        assert _row(table, "magnification", image, "annotations")["value"] == "main"
    assert _row(table, "cohort", "surgeon", "anova")["status"] == "problem"  # four surgeons, one shoulder each
    text = check_summary(table)
    assert text.startswith(f"data check: {len(table)} rows") and "PROBLEM magnification stage icc" in text


def test_every_problem_of_a_bad_study_at_once(study):
    sheet = pd.read_csv("radiographs.tsv", sep="\t", dtype=str, keep_default_na=False)
    sheet.loc[sheet["image_id"] == "R002", "height_cm"] = "1.78"  # metres
    sheet.to_csv("radiographs.tsv", sep="\t", index=False)
    (study / "annotations/R003/main.csv").unlink()  # the main observer's reading missing
    for image in ("R004", "R005", "R006", "R002"):  # a second observer: with the main one, an ICC is possible
        shutil.copy(study / f"annotations/{image}/main.csv", study / f"annotations/{image}/o2.csv")
    ann = pd.read_csv(study / "annotations/R001/main.csv")
    ann[["X", "Y"]] *= 0.136 * 100  # coordinates far off the film (not pixels)
    ann.to_csv(study / "annotations/R001/main.csv", index=False)
    ds = pydicom.dcmread(study / "dicom/R005.dcm")
    ds.PixelSpacing = [13.6, 13.6]  # the spacing 100 times too large
    ds.save_as(study / "dicom/R005.dcm")
    shoulders = pd.read_csv("shoulders.tsv", sep="\t", dtype=str, keep_default_na=False)
    shoulders.loc[shoulders["shoulder_id"] == "G02", "weight_kg"] = "9000"
    shoulders.to_csv("shoulders.tsv", sep="\t", index=False)
    (study / "shoulders/G04/postop.dcm").unlink()
    table = _check(_config(verification={"n_shoulders": 3}, sensitivity={"n_shoulders": 3, "analyses": ["rotation"]},
                           magnification={"icc_include_main_observer": True}))

    height = _row(table, "magnification", "R002", "radiograph")
    assert height["status"] == "excluded" and "plausibility.height_cm" in height["detail"]
    missing = _row(table, "magnification", "R003", "annotations")
    assert missing["status"] == "excluded" and "not annotated by the main observer 'main'" in missing["detail"]
    outside = _row(table, "magnification", "R001", "reading main")
    assert outside["status"] == "excluded" and "outside the image" in outside["detail"]
    spacing = _row(table, "magnification", "R005", "pixel_spacing")
    assert spacing["status"] == "problem" and "plausibility.image_field_mm" in spacing["detail"]
    assert _row(table, "magnification", "R004", "annotations")["value"] == "main, o2"
    # main and o2 on R004 and R006 only (R005's spacing, R002's height): too few ratings, said so
    icc = _row(table, "magnification", "stage", "icc")
    assert icc["status"] == "problem" and icc["value"] == "2 radiographs, 2 raters"
    assert "not computable: ICC needs at least 5 ratings, got 4" in icc["detail"]
    weight = _row(table, "geometry", "G02", "shoulder")
    assert weight["status"] == "excluded" and "plausibility.weight_kg" in weight["detail"]
    gone = _row(table, "geometry", "G04", "file postop_radiograph")
    assert gone["status"] == "problem" and "does not exist" in gone["detail"]
    assert _row(table, "geometry", "stage", "shoulders")["value"] == "2 included"
    for stage in ("verification", "sensitivity"):  # both draws of 3 against 2 included shoulders, named
        draw = _row(table, stage, "stage", "draw")
        assert draw["status"] == "problem" and f"set {stage}.n_shoulders: 2 or fewer" in draw["detail"]
    assert "/" + str(study).strip("/") not in " ".join(table["detail"])  # paths relative to the study


def test_segmentation_not_in_pixels_is_named(study):
    seg = pd.read_csv(study / "shoulders/G05/preop.csv")
    seg[["X", "Y"]] *= 40.0
    seg.to_csv(study / "shoulders/G05/preop.csv", index=False)
    table = _check(_config())
    row = _row(table, "geometry", "G05", "preop segmentation")
    assert row["status"] == "problem" and "outside" in row["detail"]
    assert "G05" not in set(table.loc[(table["check"] == "shoulder") & (table["status"] == "ok"), "item"])


def test_absent_and_demo_stages_are_listed(study):
    table = _check(_config(data={"geometry": {"sheet": ""}}))
    assert _row(table, "geometry", "stage", "data")["detail"] == ("not in this study: no data configured "
                                                                 "(data.geometry.sheet is empty)")
    assert "needs the geometry stage" in _row(table, "cohort", "stage", "data")["detail"]
    assert not (table["stage"].eq("geometry") & table["item"].ne("stage")).any()
    demo = _config(data={"geometry": {"sheet": "", "demo": True}}, geometry={"magnification_range_pct": [5, 21]})
    row = _row(check_inputs(check_params(demo), magnification=None, geometry=None), "cohort", "stage", "data")
    assert row["value"] == "demo" and "synthetic demo" in row["detail"]


def test_small_groups_make_the_cohort_tests_not_computable(study):
    shoulders = pd.read_csv("shoulders.tsv", sep="\t", dtype=str, keep_default_na=False)
    shoulders["sex"] = "F"
    shoulders["age_years"] = "70"
    shoulders.to_csv("shoulders.tsv", sep="\t", index=False)
    table = _check(_config())
    sex = _row(table, "cohort", "sex", "t-test")
    assert sex["status"] == "problem" and sex["value"] == "F: 4, M: 0"
    age = _row(table, "cohort", "age_years", "correlation")
    assert age["status"] == "problem" and "constant" in age["detail"]


def test_the_check_params_do_not_depend_on_key_order():
    cfg = load_config()
    reordered = dict(reversed(list(cfg.items())))
    reordered["cohort"] = dict(reversed(list(cfg["cohort"].items())))
    assert check_params(cfg) == check_params(reordered)
    assert list(check_params(reordered)) == sorted(check_params(reordered))


@pytest.mark.workflow
def test_the_check_target_writes_the_table_and_prints_the_summary(tmp_path):
    study = tmp_path / "study"
    shutil.copytree(TEMPLATE, study, ignore=shutil.ignore_patterns("results", "logs", "benchmarks", ".snakemake"))
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    proc = subprocess.run([SNAKEMAKE, "--cores", "1", "--directory", str(study), "check"], cwd=ROOT, env=env,
                          capture_output=True, text=True)
    assert proc.returncode == 0, (proc.stdout + proc.stderr)[-3000:]
    assert "data check:" in proc.stdout + proc.stderr and "PROBLEM magnification stage icc" in proc.stdout + proc.stderr
    table = targets.CHECK.under(study).read()
    assert len(table) and set(table["stage"]) >= {"magnification", "geometry", "verification", "cohort"}
    assert not (study / "results/magnification").exists() and not (study / "results/demo").exists()


def test_an_unreadable_sheet_is_one_problem_and_the_other_stages_are_still_checked(study):
    sheet = pd.read_csv("radiographs.tsv", sep="\t", dtype=str, keep_default_na=False)
    sheet.loc[0, "sex"] = "X"
    sheet.to_csv("radiographs.tsv", sep="\t", index=False)
    table = _check(_config())
    row = _row(table, "magnification", "radiographs.tsv", "sheet")
    assert row["status"] == "problem" and "sex must be F or M, got 'X'" in row["detail"]
    assert _row(table, "geometry", "stage", "shoulders")["value"] == "4 included"
