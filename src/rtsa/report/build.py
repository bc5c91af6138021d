"""Assemble provenance and write the dissertation (HTML, optional PDF)."""

from __future__ import annotations

import os
import time
from collections.abc import Iterable, Mapping
from pathlib import Path

import yaml

from rtsa.report import provenance as prov
from rtsa.report import targets
from rtsa.report.document import ImageCopies, build_page, render, table_html


def collect_provenance(config: Mapping, *, root: str | Path, raw_inputs: Iterable[str | Path],
                       depth: int, benchmarks: str | Path = "benchmarks", inputs_link: str = "",
                       checkout: str | Path | None = None, config_files: Iterable[str | Path] = (),
                       defaults: Mapping | None = None) -> dict:
    """Provenance of the build. The raw inputs are shown per folder (``depth`` levels below each
    registered raw-input folder, config ``report.raw_inputs_depth``; files, size, combined
    digest); the per-file list is ``inputs_table``, written beside the document
    (``inputs_link``, relative to it). The commit is the ``checkout``'s (default ``root``: a study
    folder's run gives the checkout it ran from). ``config_files``: the config files the run merged, in order
    (the defaults first); ``defaults``: the defaults' settings, against which the run's are
    compared (the settings that differ are listed)."""
    root = Path(root)
    inputs = prov.raw_input_checksums(raw_inputs, root=root, depth=depth)
    folders = prov.summarise_by_folder(inputs)
    times = prov.benchmark_times(root / benchmarks)
    by_stage = (times.groupby("stage", as_index=False).agg(jobs=("job", "count"), seconds=("seconds", "sum"))
                if len(times) else times)
    total = float(times["seconds"].sum()) if len(times) else 0.0
    return {
        "git": prov.git_state(checkout or root),
        "config_sha256": prov.config_hash(config),
        "config_files": prov.config_files(config_files, root, checkout or root),
        "differences_html": _differences_html(config, defaults, checkout or root),
        "date": prov.now_utc(),
        "run_time": f"{total:.1f} s summed over {len(times)} jobs (benchmark files); wall time is lower with parallel jobs",
        "times_html": table_html(by_stage, digits=1) if len(times) else "<p>No benchmark files.</p>",
        "packages_html": table_html(prov.package_versions()),
        "inputs_html": table_html(folders) if len(folders) else "<p>No raw input files.</p>",
        "inputs_table": inputs,
        "inputs_link": inputs_link,
        "n_inputs": int(len(inputs)),
        "n_input_folders": int(len(folders)),
        "inputs_depth": depth,
    }


def _differences_html(config: Mapping, defaults: Mapping | None, checkout: str | Path) -> str:
    """The settings that differ from the defaults, as a table; a path into the checkout (a default
    made absolute for a study folder's run) is shown as ``checkout/...``."""
    if defaults is None:
        return "<p>Not compared: no defaults given.</p>"
    diff = prov.config_differences(config, defaults)
    if not len(diff):
        return "<p>None: every setting is the default of config/config.yaml.</p>"
    prefix = str(Path(checkout).resolve()) + os.sep
    for col in ("default", "this run"):
        diff[col] = diff[col].str.replace(prefix, "checkout/", regex=False)
    return table_html(diff)


def build_report(spec_path: str | Path, config: Mapping, *, root: str | Path, report_dir: str | Path,
                 schema_dir: str | Path, raw_inputs: Iterable[str | Path], html_path: str | Path,
                 inputs_tsv: str | Path, pdf_path: str | Path | None = None, expected_figures: Iterable[str] | None = None,
                 registered: Iterable[str] | None = None, chapter_figures: Mapping | None = None,
                 workers: int = 1, log=None, checkout: str | Path | None = None,
                 absent: Mapping | None = None, demo_notices: Mapping | None = None,
                 config_files: Iterable[str | Path] = (), defaults: Mapping | None = None) -> list[str]:
    start = time.perf_counter()
    spec = yaml.safe_load(Path(spec_path).read_text())
    html_path = Path(html_path)

    def provenance() -> dict:
        out = collect_provenance(config, root=root, raw_inputs=raw_inputs, depth=int(config["report"]["raw_inputs_depth"]),
                                 inputs_link=Path(os.path.relpath(inputs_tsv, html_path.parent)).as_posix(),
                                 checkout=checkout, config_files=config_files, defaults=defaults)
        # the per-file checksums: the reproducibility record (the document shows them per folder)
        targets.RAW_INPUTS.write(out["inputs_table"], inputs_tsv)
        return out

    # the figures' embedded copies are made in `workers` processes from the moment build_page
    # meets the first figure, beside the rest of the page, the provenance and the PDF
    copies = ImageCopies(workers, pdf=pdf_path is not None)
    try:
        page, _ = build_page(spec, config, root=root, report_dir=report_dir, schema_dir=schema_dir,
                             provenance=provenance, expected_figures=expected_figures, registered=registered,
                             chapter_figures=chapter_figures, copies=copies, absent=absent,
                             demo_notices=demo_notices)
        # the PDF is written inside render (while the HTML's image copies are made)
        page = render(page, copies, pdf_path=pdf_path)
    finally:
        copies.close()
    html_path.parent.mkdir(parents=True, exist_ok=True)
    tmp = html_path.with_suffix(".html.part")
    tmp.write_text(page, encoding="utf-8")
    tmp.replace(html_path)
    written = [str(inputs_tsv), str(html_path)] + ([str(pdf_path)] if pdf_path else [])
    if log:
        log.info("report written (%s) in %.1f s", ", ".join(written), time.perf_counter() - start)
    return written
