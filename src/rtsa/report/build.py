"""Assemble provenance and write the dissertation (HTML, optional PDF)."""

from __future__ import annotations

import time
from collections.abc import Iterable, Mapping
from pathlib import Path

import yaml

from rtsa.report import provenance as prov
from rtsa.report.document import build_html, table_html, write_pdf


def collect_provenance(config: Mapping, *, root: str | Path, raw_inputs: Iterable[str | Path],
                       benchmarks: str | Path = "benchmarks") -> dict:
    root = Path(root)
    inputs = prov.raw_input_checksums(raw_inputs, root=root)
    times = prov.benchmark_times(root / benchmarks)
    by_stage = (times.groupby("stage", as_index=False).agg(jobs=("job", "count"), seconds=("seconds", "sum"))
                if len(times) else times)
    total = float(times["seconds"].sum()) if len(times) else 0.0
    return {
        "git": prov.git_state(root),
        "config_sha256": prov.config_hash(config),
        "date": prov.now_utc(),
        "run_time": f"{total:.1f} s summed over {len(times)} jobs (benchmark files); wall time is lower with parallel jobs",
        "times_html": table_html(by_stage, digits=1) if len(times) else "<p>No benchmark files.</p>",
        "packages_html": table_html(prov.package_versions()),
        "inputs_html": table_html(inputs) if len(inputs) else "<p>No raw input files.</p>",
        "n_inputs": int(len(inputs)),
    }


def build_report(spec_path: str | Path, config: Mapping, *, root: str | Path, report_dir: str | Path,
                 schema_dir: str | Path, raw_inputs: Iterable[str | Path], html_path: str | Path,
                 pdf_path: str | Path | None = None, expected_figures: Iterable[str] | None = None,
                 registered: Iterable[str] | None = None, chapter_figures: Mapping | None = None,
                 log=None) -> list[str]:
    start = time.perf_counter()
    spec = yaml.safe_load(Path(spec_path).read_text())
    provenance = collect_provenance(config, root=root, raw_inputs=raw_inputs)
    page = build_html(spec, config, root=root, report_dir=report_dir, schema_dir=schema_dir, provenance=provenance,
                      expected_figures=expected_figures, registered=registered, chapter_figures=chapter_figures)
    html_path = Path(html_path)
    html_path.parent.mkdir(parents=True, exist_ok=True)
    tmp = html_path.with_suffix(".html.part")
    tmp.write_text(page, encoding="utf-8")
    tmp.replace(html_path)
    written = [str(html_path)]
    if pdf_path:
        written.append(write_pdf(page, pdf_path))
    if log:
        log.info("report written (%s) in %.1f s", ", ".join(written), time.perf_counter() - start)
    return written
