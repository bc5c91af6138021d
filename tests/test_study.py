"""A study folder (docs/own-study.md): study.yaml merged over the defaults, run with
`snakemake --directory <folder>` from the checkout; a stage without data is absent (never the
demo); the magnification stage degrades to "not computable" with one observer or no automatic
readings instead of failing."""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from conftest import ROOT, SNAKEMAKE, load_config
from rtsa import source
from rtsa.magnification.statistics import auto_agreement_table, icc_table, study_statistics

TEMPLATE = "studies/template"


# --------------------------------------------------------------------------- the switch
def _study(**data) -> dict:
    cfg = load_config()
    cfg["study"]["active"] = True
    for section, values in data.items():
        cfg["data"][section].update(values)
    return cfg


def test_outside_a_study_every_stage_runs_on_the_demo():
    cfg = load_config()
    assert not source.in_study(cfg)
    assert all(source.stage_runs(cfg, s) for s in source.STAGE_DATA)
    assert source.absent_stages(cfg) == {}


def test_a_study_without_geometry_data_has_no_geometry_stages():
    cfg = _study(magnification={"sheet": "radiographs.tsv"})
    assert source.stage_runs(cfg, "magnification")
    absent = source.absent_stages(cfg)
    assert set(absent) == {"geometry", "verification", "cohort", "uncertainty", "centring", "patients"}
    assert "data.geometry.sheet is empty" in absent["geometry"]
    assert "needs the geometry stage" in absent["cohort"]


def test_a_study_asks_for_the_demo_explicitly():
    cfg = _study(geometry={"demo": True})
    assert source.stage_runs(cfg, "cohort") and "cohort" not in source.absent_stages(cfg)
    assert "magnification" in source.absent_stages(cfg)
    assert "needs the magnification stage" in source.absent_stages(cfg)["uncertainty"]  # its click noise


def test_the_demo_beside_own_data_is_named_in_the_document():
    assert source.demo_notices(load_config()) == {}  # the demo alone
    cfg = load_config()
    cfg["data"]["magnification"]["sheet"] = "radiographs.tsv"  # --configfile with one sheet, outside a study
    notices = source.demo_notices(cfg)
    assert "magnification" not in notices and "data.geometry.sheet is empty" in notices["cohort"]
    assert "synthetic demo" in notices["geometry"]
    study = _study(magnification={"sheet": "radiographs.tsv"}, geometry={"demo": True})
    assert "data.geometry.demo: true" in source.demo_notices(study)["geometry"]
    assert source.demo_notices(_study(magnification={"sheet": "r.tsv"}, geometry={"sheet": "s.tsv"})) == {}


def test_checkout_paths_are_unchanged_in_the_checkout(monkeypatch, tmp_path):
    monkeypatch.chdir(ROOT)
    assert source.checkout_path(ROOT, "config/config.yaml") == "config/config.yaml"
    monkeypatch.chdir(tmp_path)
    assert source.checkout_path(ROOT, "config/config.yaml") == str(ROOT.resolve() / "config/config.yaml")
    cfg = load_config()
    source.resolve_checkout_defaults(cfg, ROOT)
    assert Path(cfg["data"]["msk"]["model_dir"]).is_dir() and Path(cfg["msk"]["muscle_table"]).is_file()


def test_surgery_takes_no_cohort_statistics_from_an_absent_cohort_stage(tmp_path, monkeypatch):
    """Run where no results are: an existing statistics file in the working folder is an input."""
    from rtsa.surgery import targets as surgery_targets

    monkeypatch.chdir(tmp_path)

    assert surgery_targets.statistics_input(load_config()) == [load_config()["surgery"]["parameters"]["statistics"]]
    assert surgery_targets.statistics_input(_study(magnification={"sheet": "x.tsv"})) == []


# --------------------------------------------------------------------------- degradations
def _readings(observers, images=("R1", "R2", "R3")) -> pd.DataFrame:
    rows = [{"image_id": i, "patient_id": i, "observer": o, "magnification_pct": 10.0 + k + 0.1 * j}
            for k, i in enumerate(images) for j, o in enumerate(observers)]
    return pd.DataFrame(rows)


def test_icc_with_one_observer_is_not_computable():
    table = icc_table(_readings(["main"]), "main", include_main=False, not_raters=("auto",))
    row = table.iloc[0]
    assert row["name"] == "icc_2_1" and pd.isna(row["icc"])
    assert row["sentence"].startswith("Inter-observer agreement (ICC(2,1)) not computable: fewer than two observers")
    assert "magnification.icc_include_main_observer" in row["sentence"]


def test_icc_with_too_few_ratings_is_not_computable():
    """Two radiographs read by two observers are four ratings: the ICC's ANOVA needs five."""
    table = icc_table(_readings(["main", "a"], images=("R1", "R2")), "main", include_main=True)
    assert pd.isna(table.iloc[0]["icc"]) and table.iloc[0]["n_targets"] == 2
    assert "not computable: ICC needs at least 5 ratings, got 4" in table.iloc[0]["sentence"]


def test_icc_with_two_observers_is_computed():
    table = icc_table(_readings(["main", "a", "b"]), "main", include_main=False)
    assert table.iloc[0]["n_raters"] == 2 and not pd.isna(table.iloc[0]["icc"])


@pytest.mark.parametrize("observers, enabled, why", [
    (["main"], True, "read none of the films"),
    (["main"], False, "switched off (magnification.autoread.enabled: false)"),
])
def test_agreement_without_automatic_readings_is_not_computable(observers, enabled, why):
    table = auto_agreement_table(_readings(observers), "main", "auto", auto_enabled=enabled)
    assert list(table["name"]) == ["auto_agreement"]
    assert "not computable" in table.iloc[0]["sentence"] and why in table.iloc[0]["sentence"]


def test_fig108_says_not_computable(tmp_path):
    from rtsa.figures.magnification import fig108_auto_bland_altman

    agreement = auto_agreement_table(_readings(["main"]), "main", "auto", auto_enabled=False)
    files = fig108_auto_bland_altman(_readings(["main"]), agreement, "main", "auto", stem=tmp_path / "fig108",
                                     style=load_config()["figures"])
    assert any(Path(f).suffix == ".png" and Path(f).stat().st_size > 0 for f in files)


def test_readings_auto_needs_the_reader():
    from rtsa.magnification import targets

    cfg = load_config()
    cfg["magnification"]["autoread"]["enabled"] = False
    assert targets.config_problems(cfg) == []
    assert targets.AUTOREAD not in targets.outputs(cfg) and targets.auto_inputs(cfg) == {}
    cfg["magnification"]["readings"] = "auto_where_missing"
    assert "magnification.autoread.enabled" in targets.config_problems(cfg)[0]


def test_the_draw_names_its_config_key():
    from rtsa.errors import InputDataError
    from rtsa.verification.selection import choose_shoulders

    sheet = pd.DataFrame({"shoulder_id": ["S1", "S2"], "excluded": [False, False]})
    with pytest.raises(InputDataError, match=r"config verification.n_shoulders = 5: at most 2"):
        choose_shoulders(sheet, 5, 1, path="shoulders.tsv", key="verification.n_shoulders")


def test_the_document_states_an_absent_stage():
    from rtsa.report.document import absent_block

    block = absent_block({"id": "geometry", "title": "Geometry", "requires": ["geometry.COHORT"]},
                         "no data configured (data.geometry.sheet is empty)")
    assert block["missing"] == "Not in this study: no data configured (data.geometry.sheet is empty)."
    assert not block["tables"] and not block["figures"]


# --------------------------------------------------------------------------- small samples
def test_shapiro_wilk_words_no_evidence_not_normality():
    from rtsa.stats import shapiro_wilk
    from rtsa.stats.sentences import normality

    words = normality(shapiro_wilk([10.1, 11.9, 12.4, 13.0]), 0.05)
    assert words.startswith("showed no evidence against normality (Shapiro-Wilk W = ") and words.endswith("n = 4)")
    assert "normally distributed" not in words
    assert normality(shapiro_wilk([1.0, 2.0]), 0.05) == ("was not tested for normality (Shapiro-Wilk needs at "
                                                         "least 3 values, n = 2)")


def test_a_constant_predictor_is_not_tested():
    from rtsa.cohort.statistics import pearson_rows

    cfg = load_config()["cohort"]
    cohort = pd.DataFrame({"age_years": [70.0] * 4, "prolongation_axial_mm": [10.0, 12.0, 15.0, 11.0]})
    row = pearson_rows(cohort, "prolongation_axial_mm", ["age_years"], cfg)[0]
    assert "not tested, not computable: age is constant" in row["sentence"]
    assert not np.isinf(row.get("statistic", np.nan)) and pd.isna(row.get("p", np.nan))


def test_the_magnification_statistics_of_a_constant_weight_say_not_tested():
    cohort = pd.DataFrame({"image_id": list("abcde"), "patient_id": list("abcde"), "sex": list("FFMMF"),
                           "age": 70, "height_cm": [160.0, 170.0, 175.0, 180.0, 165.0], "weight_kg": 80.0,
                           "diameter_mm": 40.0, "magnification_pct": [10.0, 12.0, 13.0, 15.0, 11.0]})
    try:
        table, _ = study_statistics(cohort, 0.05, 10)
    except Exception as exc:  # the regression of a constant weight is singular: say so, not inf
        pytest.fail(f"study_statistics failed on a constant weight: {exc}")
    row = table[table["name"] == "pearson_weight"].iloc[0]
    assert "not tested, not computable: weight is constant" in row["sentence"]
    ols_rows = table[table["name"] == "ols_weight_height"]
    assert len(ols_rows) == 1 and "not fitted, not computable: weight is constant" in ols_rows.iloc[0]["sentence"]


# --------------------------------------------------------------------------- the template, end to end
def _tracked_copy(dest: Path) -> Path:
    out = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout
    for name in (f for f in out.decode().split("\0") if f):
        if (ROOT / name).is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / name, dest / name)
    return dest


@pytest.mark.workflow
def test_the_template_study_builds_its_document_without_the_demo(tmp_path):
    """The documented commands, in a copy of the checkout: check, then the run; the document and
    results land in the study folder, with no demo anywhere."""
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    repo = _tracked_copy(tmp_path / "rtsa")
    env = {**os.environ, "PYTHONPATH": str(repo / "src")}

    def snakemake(*args):
        proc = subprocess.run([SNAKEMAKE, "--cores", "2", "--directory", TEMPLATE, *args, "--quiet", "rules"],
                              cwd=repo, env=env, capture_output=True, text=True)
        assert proc.returncode == 0, f"snakemake {' '.join(args)}:\n{proc.stdout[-4000:]}\n{proc.stderr[-4000:]}"
        return proc.stdout + proc.stderr

    plan = snakemake("-n")
    assert "demo_" not in plan and "msk_" not in plan and "geometry_sheet" in plan
    assert "data check:" in snakemake("check")
    study = repo / TEMPLATE
    assert (study / "results/check/inputs.tsv").is_file() and not (study / "results/cohort").exists()
    snakemake()
    html = (study / "results/report/dissertation.html").read_text()
    assert "Inter-observer agreement (ICC(2,1)) not computable" in html
    assert "Not in this study" not in html  # both data stages configured; msk switched off by data.msk.model_dir
    for fig in ("fig71_magnification_histogram", "fig72_magnification_regression", "fig73_cor_shift_histogram"):
        assert (study / f"results/figures/{fig}.png").is_file(), fig
    cohort = pd.read_csv(study / "results/geometry/cohort.tsv", sep="\t", dtype=str)
    shoulders = pd.read_csv(study / "shoulders.tsv", sep="\t", dtype=str)
    assert sorted(cohort["shoulder_id"]) == sorted(shoulders["shoulder_id"])
    # no demo: nothing generated, no demo file among the raw inputs, nothing written into the checkout
    assert not (study / "results/demo").exists() and not (repo / "results").exists()
    raw = pd.read_csv(study / "results/report/raw_inputs.tsv", sep="\t")
    assert len(raw) and not raw["file"].str.contains("results/demo").any()
    assert raw["file"].str.contains("humerus.stl").sum() == len(shoulders)
    assert "Validation on the demo cohort" not in html
    assert not (study / "results/geometry/validation.tsv").exists()
    per_image = pd.read_csv(study / "results/magnification/per_image.tsv", sep="\t", dtype=str)
    sheet = pd.read_csv(study / "radiographs.tsv", sep="\t", dtype=str)
    assert set(per_image["image_id"]) <= set(sheet["image_id"])
    # what shaped the results: the overlay with its hash and text, the settings it changed, no absolute path
    overlay_text = (study / "study.yaml").read_text()
    assert hashlib.sha256(overlay_text.encode()).hexdigest() in html and "checkout/config/config.yaml" in html
    assert "<td>data.magnification.sheet</td>" in html.replace("<wbr>", "") and str(tmp_path) not in html

    # the same radiographs without the shoulders: the geometry chapters say they are not in the study
    mag_only = repo / "studies" / "magnification-only"
    mag_only.mkdir()
    for name in ("radiographs.tsv", "dicom", "annotations"):
        (shutil.copytree if (study / name).is_dir() else shutil.copy2)(study / name, mag_only / name)
    overlay = yaml.safe_load((study / "study.yaml").read_text())
    del overlay["data"]["geometry"]
    (mag_only / "study.yaml").write_text(yaml.safe_dump(overlay))
    proc = subprocess.run([SNAKEMAKE, "--cores", "2", "--directory", "studies/magnification-only", "--quiet", "rules"],
                          cwd=repo, env=env, capture_output=True, text=True)
    assert proc.returncode == 0, (proc.stdout + proc.stderr)[-4000:]
    html = (mag_only / "results/report/dissertation.html").read_text()
    assert "Not in this study: no data configured (data.geometry.sheet is empty)." in html
    assert "Not in this study: it needs the geometry stage" in html
    assert not (mag_only / "results/geometry").exists() and not (mag_only / "results/demo").exists()


@pytest.mark.workflow
def test_a_study_plans_the_demo_only_when_it_asks(tmp_path):
    study = tmp_path / "study"
    study.mkdir()
    overlay = {"data": {"geometry": {"demo": True}}}
    (study / "study.yaml").write_text(yaml.safe_dump(overlay))
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}

    def plan():
        return subprocess.run([SNAKEMAKE, "-n", "--directory", str(study), "--quiet", "rules"], cwd=ROOT, env=env,
                              capture_output=True, text=True)

    # without magnification data the geometry scan range cannot be the magnification study's
    proc = plan()
    assert proc.returncode != 0 and "geometry.magnification_range_pct" in proc.stdout + proc.stderr
    overlay["geometry"] = {"magnification_range_pct": [5.0, 21.0]}
    (study / "study.yaml").write_text(yaml.safe_dump(overlay))
    proc = plan()
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert "demo_geometry" in proc.stdout and "demo_magnification" not in proc.stdout
    assert "magnification_statistics" not in proc.stdout


@pytest.mark.workflow
def test_a_study_with_shoulders_checks_its_draws_at_start(tmp_path):
    """A study with its own geometry sheet (two demo-made shoulders written into the folder): the
    check at start names verification.n_shoulders when the draw exceeds the included shoulders;
    with draws that fit, the target `check` lists both shoulders."""
    from rtsa.demo.generate import generate_geometry

    cfg = load_config()
    demo = {**cfg["demo"]["geometry"], "anatomy": "analytic", "only_shoulders": ["G02", "G04"]}
    study = tmp_path / "study"
    generate_geometry(demo, cfg["demo"]["seed"], study / "data")
    (study / "data" / "ground_truth.tsv").unlink()  # a study has no truth
    overlay = {"data": {"geometry": {"sheet": "data/shoulders.tsv"}, "msk": {"model_dir": ""}},
               "geometry": {"magnification_range_pct": [5.0, 21.0]}}
    (study / "study.yaml").write_text(yaml.safe_dump(overlay))
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}

    def snakemake(*args):
        return subprocess.run([SNAKEMAKE, "--cores", "2", "--directory", str(study), *args, "--quiet", "rules"],
                              cwd=ROOT, env=env, capture_output=True, text=True)

    proc = snakemake("-n")
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert "config verification.n_shoulders = 5: the geometry sheet data/shoulders.tsv has 2 included" in out
    assert "config sensitivity.n_shoulders = 3" in out
    overlay.update(verification={"n_shoulders": 2}, sensitivity={"n_shoulders": 2})
    (study / "study.yaml").write_text(yaml.safe_dump(overlay))
    proc = snakemake("check")
    assert proc.returncode == 0, (proc.stdout + proc.stderr)[-3000:]
    checked = pd.read_csv(study / "results/check/inputs.tsv", sep="\t", dtype=str)
    assert sorted(checked.loc[checked["check"].eq("shoulder") & checked["status"].eq("ok"), "item"]) == ["G02", "G04"]
    assert not (study / "results/demo").exists() and not (study / "results/magnification").exists()
