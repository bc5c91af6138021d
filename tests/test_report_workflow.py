"""End to end: the whole dissertation on a small demo configuration, in a copy of the workflow.

Checks that the document builds with every registered figure and table, that no placeholder is
left, that the exclusion flows and provenance are there, that a figure-style change plans only
figure and report jobs, and that without a musculoskeletal model the document still builds and
says what is missing."""

from __future__ import annotations

import itertools
import re
import subprocess

import pytest
import yaml

from conftest import ROOT, SNAKEMAKE, copy_workflow, load_config, run_snakemake, write_config
from rtsa.figures.registry import FIGURES
from rtsa.geometry import targets as GEO
from rtsa.report import targets as REPORT

pytestmark = [pytest.mark.workflow]

HTML = REPORT.HTML
ARCHIVE = f"{REPORT.DIR}/workflow.zip"  # snakemake --report (docs/report.md)


def small_config() -> dict:
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    cfg["demo"]["magnification"].update(n_images=14, n_independent_images=5, n_independent_observers=3)
    # enough shoulders for every group comparison (>= 2 per group), G17 is flagged in the sheet
    cfg["demo"]["geometry"]["only_shoulders"] = ["G02", "G04", "G05", "G06", "G09", "G12", "G13", "G17"]
    cfg["demo"]["geometry"]["anatomy"] = "analytic"  # fast
    cfg["geometry"].update(rotation_increment_deg=10.0, magnification_range_pct=[5.0, 20.0],
                           magnification_step_pct=1.0)
    cfg["verification"]["n_shoulders"] = 1
    cfg["sensitivity"].update(n_shoulders=1, analyses=["rotation"])
    cfg["sensitivity"]["grids"]["rotation"] = [18, 36]
    m = cfg["msk"]
    m["trials"] = {"abd01": "abduction", "flx01": "flexion", "shrug01": "shrug"}
    m["models"] = ["thelen", "mclean"]
    m["max_frames"] = 4
    s = cfg["surgery"]["safe_zone"]
    s["trials"] = {"abduction": "abd01", "flexion": "flx01"}
    s["prolongation_mm"] = {"start": 0.0, "stop": 20.0, "step": 20.0}
    s["lateral_mm"] = {"start": -10.0, "stop": 10.0, "step": 10.0}
    s["angles_deg"] = [30.0, 90.0]
    cfg["patients"]["posture"]["angle_deg"] = 90.0  # one of the grid's angles
    cfg["figures"].update(dpi=72, formats=["pdf", "png"])
    return cfg


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    wd = copy_workflow(tmp_path_factory.mktemp("report") / "wf", small_config())
    run_snakemake(wd, "report")
    return wd


def _dry_jobs(wd, cfg) -> set[str]:
    """The rules that `snakemake -n report` plans, from the first job-stats table: a "job count"
    header, a dashed rule, one line per rule, then "total"."""
    write_config(wd, cfg)
    proc = run_snakemake(wd, "-n", "report")
    out = proc.stdout + proc.stderr
    if "Job stats:" not in out:
        return set()
    rows = (line.split() for line in out.split("Job stats:")[1].splitlines()[3:])
    return set(words[0] for words in itertools.takewhile(lambda w: w and w[0] != "total", rows))


def test_document_builds_complete(built):
    page = (built / HTML).read_text()
    assert (built / REPORT.PDF).stat().st_size > 10_000
    assert "{{" not in page and "{%" not in page
    assert "This part was not built" not in page  # every chapter had its inputs
    assert "is not made in this configuration" not in page or "Fig. 5" in page  # only unconfigured analyses
    for chapter in ("magnification", "geometry", "verification", "cohort", "msk", "surgery", "patients", "provenance"):
        assert f'id="{chapter}"' in page
    figures = set(re.findall(r'<figure id="([^"]+)"', page))
    made = {p.stem for p in (built / FIGURES).glob("*.png")}
    assert made and made <= figures  # every figure the workflow made is in the document
    assert "Fig. 71" in page and "Fig. 82" in page and "Fig. 101" in page
    # the variants of the settings ran in the default run (one row per variant of msk.variants, the
    # thesis's and the run's first) and are in the joint-load chapter with their sentences
    from rtsa.msk import targets as msk_targets

    variants = msk_targets.VARIANTS.read(built / msk_targets.VARIANTS)
    assert variants["variant"].tolist()[:2] == ["thesis", "default"]
    assert len(variants) == 2 + len(load_config()["msk"]["variants"])
    assert "Variants of the settings" in page and "With the run's settings the reference model gives" in page
    # exclusion flows: 14 radiographs -> 4 excluded -> 10 patients
    assert "14 radiographs &rarr; 4 excluded &rarr; 10 patients" in page
    assert "8 shoulders &rarr; 1 excluded &rarr; 7 shoulders analysed" in page
    # provenance
    assert "config SHA-256" in page and "pingouin" in page and 'href="raw_inputs.tsv"' in page
    assert re.search(r"[0-9a-f]{64}", page)
    # the document lists the raw inputs per folder, the TSV beside it every file
    raw = (built / REPORT.RAW_INPUTS).read_text()
    assert "TSM_subject_noWeight.osim" in raw and "slice_" in raw and "slice_" not in page


def test_document_check(built):
    """The built document passes the document check (docs/report.md): no absolute path (nor the
    run's folder), no whole-number column with decimals, every figure and table numbered, every
    published-findings row with its basis and rule, no image cut or split by a page break; and it
    says that its data are the generated demo's."""
    from rtsa.report.document_check import html_problems, layout_problems

    page = (built / HTML).read_text()
    assert html_problems(page, forbidden=[str(built), str(ROOT)]) == []
    assert layout_problems(page) == []
    assert "generated demo cohort with known truth" in page and page.count("Data of this chapter") >= 5


def test_snakemake_report_archive(built):
    import zipfile

    proc = subprocess.run([SNAKEMAKE, "--report", ARCHIVE], cwd=built,
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    with zipfile.ZipFile(built / ARCHIVE) as z:
        names = z.namelist()
    assert any(n.endswith("fig71_magnification_histogram.png") for n in names)
    assert any(n.endswith("safe_zone.tsv") for n in names)
    # the gallery folder's files, one entry each (report(directory(...), patterns=...))
    gallery = {p.name for p in (built / GEO.GALLERY).glob("*.png")}
    assert gallery and gallery <= {n.rsplit("/", 1)[-1] for n in names}


def test_figure_style_change_plans_only_figure_and_report_jobs(built):
    cfg = small_config()
    cfg["figures"]["preset"] = "single_column"
    jobs = _dry_jobs(built, cfg)
    assert "report" in jobs
    # the patients' cards embed the gallery's drawings: they are drawn again with it
    not_figures = {j for j in jobs if j not in ("report", "geometry_gallery", "patients_cards")
                   and not j.startswith("fig") and "figure" not in j}
    assert not_figures == set()
    assert "geometry_gallery" in jobs  # the shoulder gallery is re-drawn (one job), not the geometry
    assert {"figures_magnification", "figures_cohort"} <= set(jobs)  # one figure job per stage


def test_document_without_a_model_says_what_is_missing(built):
    cfg = small_config()
    cfg["data"]["msk"]["model_dir"] = ""
    write_config(built, cfg)
    run_snakemake(built, "report")
    page = (built / HTML).read_text()
    assert "This part was not built: no musculoskeletal model was configured or found" in page
    assert 'id="magnification"' in page and "Fig. 71" in page
    # restore for other tests of the module
    write_config(built, small_config())
