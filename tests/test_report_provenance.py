"""The document's raw-input table: one row per folder (files, bytes, combined digest), while every
file's SHA-256 stays in the TSV beside the document."""

from __future__ import annotations

import hashlib
import subprocess

import pandas as pd
import pytest

from rtsa.report import provenance as prov
from rtsa.report import targets as report_targets


def _series(root, shoulder, n):
    ct = root / "raw" / "shoulders" / shoulder / "ct"
    ct.mkdir(parents=True)
    for i in range(n):
        (ct / f"slice_{i:03d}.dcm").write_bytes(f"{shoulder} slice {i}".encode() * (i + 1))
    (ct.parent / "preop.csv").write_text(f"{shoulder} x,y\n")
    return ct


def _summary(root, depth=2):
    files = prov.raw_input_checksums([root / "raw"], root=root, depth=depth)
    return files, prov.summarise_by_folder(files)


def test_a_folder_of_n_files_is_one_row_whose_digest_follows_each_file(tmp_path):
    n = 12
    ct = _series(tmp_path, "G01", n)
    _series(tmp_path, "G02", 5)
    (tmp_path / "raw" / "sheet.tsv").write_text("shoulder_id\nG01\nG02\n")
    files, summary = _summary(tmp_path)
    # every file keeps its own row in the per-file table
    assert len(files) == n + 1 + 5 + 1 + 1
    assert list(summary["folder"]) == ["raw", "raw/shoulders/G01", "raw/shoulders/G02"]
    g01 = summary.set_index("folder").loc["raw/shoulders/G01"]
    assert g01["files"] == n + 1
    assert g01["bytes"] == sum(p.stat().st_size for p in ct.parent.rglob("*") if p.is_file())
    before = summary.set_index("folder")["sha256"]

    # one changed slice changes that shoulder's digest and no other
    (ct / "slice_007.dcm").write_bytes(b"edited")
    after = _summary(tmp_path)[1].set_index("folder")["sha256"]
    assert after["raw/shoulders/G01"] != before["raw/shoulders/G01"]
    assert after.drop("raw/shoulders/G01").equals(before.drop("raw/shoulders/G01"))

    # a renamed file with the same content changes it too (the paths are part of the digest)
    (ct / "slice_007.dcm").rename(ct / "slice_007b.dcm")
    renamed = _summary(tmp_path)[1].set_index("folder")["sha256"]
    assert renamed["raw/shoulders/G01"] != after["raw/shoulders/G01"]


def test_folder_digest_is_sha256sum_of_the_sorted_file_list(tmp_path):
    ct = _series(tmp_path, "G01", 4)
    files, summary = _summary(tmp_path)
    folder = ct.parent
    # recomputed independently: sha256sum's lines for the sorted relative paths, hashed
    names = sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file())
    text = "".join(f"{hashlib.sha256((folder / n).read_bytes()).hexdigest()}  {n}\n" for n in names)
    want = hashlib.sha256(text.encode()).hexdigest()
    assert summary.set_index("folder").loc["raw/shoulders/G01", "sha256"] == want
    try:
        out = subprocess.run("find . -type f -printf '%P\\n' | LC_ALL=C sort | xargs sha256sum | sha256sum",
                             shell=True, cwd=folder, capture_output=True, text=True, check=True).stdout.split()[0]
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("no GNU find / sha256sum")
    assert out == want


def test_depth_sets_the_rows_and_single_files_go_under_their_folder(tmp_path):
    _series(tmp_path, "G01", 3)
    _series(tmp_path, "G02", 3)
    model = tmp_path / "model" / "m.osim"
    model.parent.mkdir()
    model.write_text("<OpenSimDocument/>")
    files = prov.raw_input_checksums([tmp_path / "raw", model], root=tmp_path, depth=0)
    assert list(files.columns) == report_targets.RAW_INPUTS.columns  # the table beside the document
    summary = prov.summarise_by_folder(files)
    assert list(summary["folder"]) == ["model", "raw"]
    assert summary.set_index("folder").loc["raw", "files"] == 2 * (3 + 1)
    deep = prov.summarise_by_folder(prov.raw_input_checksums([tmp_path / "raw"], root=tmp_path, depth=3))
    assert "raw/shoulders/G01/ct" in set(deep["folder"]) and "raw/shoulders/G01" in set(deep["folder"])
    assert deep["files"].sum() == 8


def test_a_file_under_two_registered_folders_is_counted_once_in_the_more_specific(tmp_path):
    _series(tmp_path, "G01", 3)
    files = prov.raw_input_checksums([tmp_path / "raw", tmp_path / "raw" / "shoulders" / "G01" / "ct"],
                                     root=tmp_path, depth=0)
    assert files["file"].is_unique and len(files) == 4
    summary = prov.summarise_by_folder(files).set_index("folder")
    assert summary.loc["raw/shoulders/G01/ct", "files"] == 3 and summary.loc["raw", "files"] == 1


def test_build_report_writes_the_per_file_table_beside_the_document(tmp_path):
    from conftest import ROOT
    from rtsa.report.build import build_report

    _series(tmp_path, "G01", 6)
    spec = tmp_path / "spec.yaml"
    spec.write_text("title: T\nchapters: []\n")
    (tmp_path / "captions").mkdir()
    out = tmp_path / "results" / "report"
    build_report(spec, {"report": {"pdf": False, "raw_inputs_depth": 2}}, root=tmp_path,
                 report_dir=tmp_path / "captions", schema_dir=ROOT / "config" / "schema",
                 raw_inputs=[tmp_path / "raw"], html_path=out / "d.html", inputs_tsv=out / "raw_inputs.tsv")
    table = pd.read_csv(out / "raw_inputs.tsv", sep="\t")
    assert len(table) == 7 and table["sha256"].str.fullmatch(r"[0-9a-f]{64}").all()
    page = (out / "d.html").read_text()
    assert "7 files in 1 folder)" in page and 'href="raw_inputs.tsv"' in page
    assert "slice_003.dcm" not in page  # the per-file list is in the TSV, not in the document


def test_files_outside_the_checkout_are_shown_from_their_data_root_never_absolute(tmp_path):
    """A study (or model) folder beside the checkout, given directly or through a symbolic link
    inside it: the table shows paths relative to the checkout or to the data root."""
    checkout, study = tmp_path / "checkout", tmp_path / "elsewhere" / "study"
    checkout.mkdir()
    (study / "images").mkdir(parents=True)
    (study / "images" / "R001.dcm").write_bytes(b"x")
    (study / "radiographs.tsv").write_text("image_id\n")
    (checkout / "linked").symlink_to(study, target_is_directory=True)
    for given in (study, checkout / "linked"):
        files = prov.raw_input_checksums([given, study / "radiographs.tsv"], root=checkout, depth=0)
        assert not any(str(tmp_path) in v for v in files[["file", "folder"]].to_numpy().ravel())
        prefix = "study" if given == study else "linked"
        assert set(files["file"]) == {f"{prefix}/images/R001.dcm", f"{prefix}/radiographs.tsv"}
        assert set(files["folder"]) == {prefix}


def test_the_settings_that_differ_from_the_defaults_are_listed_whatever_the_key_order():
    defaults = {"magnification": {"alpha": 0.05, "autoread": {"enabled": True, "candidates": 4}}, "data": {"sheet": ""}}
    run = {"data": {"sheet": "sheet.tsv"}, "magnification": {"autoread": {"candidates": 4, "enabled": False},
                                                              "alpha": 0.05}, "study": {"active": True}}
    diff = prov.config_differences(run, defaults).set_index("setting")
    assert list(diff.index) == ["data.sheet", "magnification.autoread.enabled", "study.active"]
    assert diff.loc["data.sheet", "default"] == '""' and diff.loc["data.sheet", "this run"] == '"sheet.tsv"'
    assert diff.loc["study.active", "default"] == "(not set)"
    assert prov.config_differences(defaults, defaults).empty


def test_the_document_records_each_config_file_with_its_hash_and_an_overlay_with_its_text(tmp_path):
    from conftest import ROOT
    from rtsa.report.build import build_report

    checkout = tmp_path / "checkout"
    (checkout / "config").mkdir(parents=True)
    default = checkout / "config" / "config.yaml"
    default.write_text("report: {pdf: false, raw_inputs_depth: 2}\nalpha: 0.05\n")
    study = tmp_path / "study"
    (study / "raw").mkdir(parents=True)
    (study / "raw" / "a.txt").write_text("a")
    overlay = study / "study.yaml"
    overlay.write_text("alpha: 0.01\n")
    spec = study / "spec.yaml"
    spec.write_text("title: T\nchapters: []\n")
    (study / "captions").mkdir()
    out = study / "results" / "report"
    build_report(spec, {"report": {"pdf": False, "raw_inputs_depth": 2}, "alpha": 0.01}, root=study,
                 report_dir=study / "captions", schema_dir=ROOT / "config" / "schema", raw_inputs=[study / "raw"],
                 html_path=out / "d.html", inputs_tsv=out / "raw_inputs.tsv", checkout=checkout,
                 config_files=[str(default), str(overlay)],
                 defaults={"report": {"pdf": False, "raw_inputs_depth": 2}, "alpha": 0.05})
    page = (out / "d.html").read_text()
    assert "checkout/config/config.yaml" in page and str(tmp_path) not in page  # never an absolute path
    assert hashlib.sha256(overlay.read_bytes()).hexdigest() in page
    assert hashlib.sha256(default.read_bytes()).hexdigest() in page
    assert "alpha: 0.01" in page  # the overlay's text
    assert "<td>alpha</td>" in page and "0.01" in page  # the setting that differs
