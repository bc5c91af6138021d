"""The dissertation builder: placeholders are filled from config and results, missing parts
become statements, every figure is included, provenance is complete."""

from __future__ import annotations

import importlib.util

import pandas as pd
import pytest

from pathlib import Path

from rtsa.io import FLOAT, STR, Table
from rtsa.msk import targets as MSK
from rtsa.report.build import collect_provenance
from rtsa.report.document import ReportError, build_html, render_text, Context
from rtsa.report.tables import contracts
from rtsa.verification import targets as VER
from conftest import ROOT

# a made-up stage's table beside every stage's: the spec names it x.STATS
STATS = Table("made_up/x/stats.tsv", "test of a made-up stage", {"name": STR, "estimate": FLOAT, "sentence": STR})
TABLES = {**contracts(), "x.STATS": STATS}


def _ctx(tmp_path, config):
    return Context(config=config, root=tmp_path, report_dir=tmp_path / "captions", schema_dir=ROOT / "config" / "schema",
                   tables=TABLES)


def _results(tmp_path):
    STATS.under(tmp_path).write(pd.DataFrame({"name": ["t", "u"], "estimate": [1.23456, 2.0],
                                              "sentence": ["Sentence one.", "Sentence two."]}))


def test_template_reads_config_and_results(tmp_path):
    _results(tmp_path)
    ctx = _ctx(tmp_path, {"a": {"b": 36.6}})
    text = render_text('D = {{ cfg("a.b") }} mm, e = {{ value("x.STATS", "estimate", digits=2, name="t") }}', ctx)
    assert text == "D = 36.6 mm, e = 1.23"
    with pytest.raises(ReportError, match="no key"):
        render_text('{{ cfg("a.c") }}', ctx)
    with pytest.raises(Exception):  # StrictUndefined: an unknown placeholder is an error, never blank
        render_text("{{ nothing_here }}", ctx)
    with pytest.raises(ReportError, match="2 rows match"):
        render_text('{{ value("x.STATS", "estimate") }}', ctx)
    assert render_text('{{ n_rows("x.STATS") }} rows in {{ path("x.STATS") }}', ctx) == f"2 rows in {STATS}"


def test_a_table_is_named_by_its_contract_and_an_unknown_name_is_an_error(tmp_path):
    _results(tmp_path)
    ctx = _ctx(tmp_path, {})
    assert ctx.contract("verification.SENS_TABLE(analysis=rotation)") == VER.SENS_TABLE.format(analysis="rotation")
    for name, why in (("x.NOTHING", "unknown table 'x.NOTHING'"), (str(STATS), "unknown table"),
                      ("verification.SENS_TABLE", "takes the wildcards")):
        with pytest.raises(ReportError, match=why):
            render_text(f'{{{{ value("{name}", "estimate", name="t") }}}}', ctx)
    spec = {"title": "T", "chapters": [{"id": "one", "title": "One", "requires": ["x.MISSPELT"]}]}
    with pytest.raises(ReportError, match="x.MISSPELT"):
        build_html(spec, {}, root=tmp_path, report_dir=tmp_path, schema_dir=ROOT / "config" / "schema", provenance={},
                   tables=TABLES)


def test_the_document_reads_a_table_with_its_contract(tmp_path):
    """Identifiers stay text (007, not 7); a table whose columns are not its contract's is refused, naming it."""
    ids = Table("made_up/x/ids.tsv", "shoulder", {"shoulder_id": STR, "estimate": FLOAT})
    ids.under(tmp_path).write(pd.DataFrame({"shoulder_id": ["007"], "estimate": [1.0]}))
    ctx = Context(config={}, root=tmp_path, report_dir=tmp_path, schema_dir=ROOT / "config" / "schema",
                  tables={"x.IDS": ids, "x.STATS": STATS})
    assert ctx.value("x.IDS", "shoulder_id") == "007" and ctx.n_rows("x.IDS", shoulder_id="007") == 1
    STATS.under(tmp_path).check(pd.DataFrame(columns=STATS.columns))
    pd.DataFrame({"name": ["t"], "estimate": [1.0]}).to_csv(tmp_path / STATS, sep="\t", index=False)
    with pytest.raises(Exception, match=r"stats\.tsv.*missing \['sentence'\]"):
        ctx.table("x.STATS")


def test_missing_chapter_is_a_statement_and_the_rest_builds(tmp_path):
    _results(tmp_path)
    (tmp_path / "captions").mkdir()
    spec = {
        "title": "T",
        "chapters": [
            {"id": "one", "title": "One", "requires": ["x.STATS"], "method": "Method text.",
             "sentences": [{"file": "x.STATS"}]},
            {"id": "two", "title": "Two", "requires": ["msk.SUMMARY"],
             "missing": "no musculoskeletal model configured", "figures": ["fig82_load"]},
        ],
    }
    prov = collect_provenance({"a": 1}, root=tmp_path, raw_inputs=[(tmp_path / STATS).parent], depth=2)
    page = build_html(spec, {"a": 1}, root=tmp_path, report_dir=tmp_path / "captions",
                      schema_dir=ROOT / "config" / "schema", provenance=prov, tables=TABLES)
    assert "Sentence one." in page and "Sentence two." in page
    assert "This part was not built: no musculoskeletal model configured" in page
    assert f"Missing: {MSK.SUMMARY}." in page  # the missing table's file
    assert prov["n_inputs"] == 1 and prov["n_input_folders"] == 1
    assert Path(STATS).parent.as_posix() in prov["inputs_html"].replace("<wbr>", "") and "stats.tsv" in set(prov["inputs_table"]["file"].str.rsplit("/", n=1).str[-1])


def test_left_over_results_of_another_configuration_are_not_reported(tmp_path):
    # the x.STATS table exists on disk but this configuration's workflow did not register it
    _results(tmp_path)
    (tmp_path / "captions").mkdir()
    spec = {"title": "T", "chapters": [{"id": "one", "title": "One", "requires": ["x.STATS"],
                                        "missing": "stage switched off", "sentences": [{"file": "x.STATS"}]}]}
    prov = collect_provenance({"a": 1}, root=tmp_path, raw_inputs=[], depth=2)
    kw = dict(root=tmp_path, report_dir=tmp_path / "captions", schema_dir=ROOT / "config" / "schema", provenance=prov,
              tables=TABLES)
    page = build_html(spec, {"a": 1}, registered=[MSK.SUMMARY], **kw)
    assert "This part was not built: stage switched off" in page and "Sentence one." not in page
    page = build_html(spec, {"a": 1}, registered=[STATS], **kw)
    assert "This part was not built" not in page and "Sentence one." in page


def test_unlisted_figures_are_still_included(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figs = tmp_path / "results" / "figures"
    figs.mkdir(parents=True)
    fig, ax = plt.subplots()
    fig.savefig(figs / "fig99_extra.png")
    plt.close(fig)
    (tmp_path / "captions").mkdir()
    (tmp_path / "captions" / "fig99.rst").write_text("Caption with {{ snakemake.config['k'] }} steps.")
    page = build_html({"title": "T", "chapters": []}, {"k": 7}, root=tmp_path, report_dir=tmp_path / "captions",
                      schema_dir=ROOT / "config" / "schema",
                      provenance=collect_provenance({}, root=tmp_path, raw_inputs=[], depth=2))
    assert "Fig. 99" in page and "Caption with 7 steps." in page and "data:image/png;base64," in page


def test_figures_embedded_in_parallel_give_the_same_page(tmp_path):
    """build_html's workers prepare the embedded PNG copies side by side: the same bytes, each
    figure in its own place, no placeholder left."""
    import base64
    import re

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figs = tmp_path / "results" / "figures"
    figs.mkdir(parents=True)
    (tmp_path / "captions").mkdir()
    for i, colour in enumerate(["red", "green", "blue", "black", "orange"]):
        fig, ax = plt.subplots(figsize=(2 + i, 2))
        ax.plot([0, 1], [0, i], color=colour)
        fig.savefig(figs / f"fig9{i}_extra.png")
        plt.close(fig)
        (tmp_path / "captions" / f"fig9{i}.rst").write_text(f"Caption {i}.")
    kw = dict(root=tmp_path, report_dir=tmp_path / "captions", schema_dir=ROOT / "config" / "schema",
              provenance=collect_provenance({}, root=tmp_path, raw_inputs=[], depth=2))
    one = build_html({"title": "T", "chapters": []}, {}, workers=1, **kw)
    two = build_html({"title": "T", "chapters": []}, {}, workers=2, **kw)
    assert one == two and "rtsa-embed:" not in one
    data = re.findall(r'src="data:image/png;base64,([^"]+)"', one)
    assert len(data) == 5 and len(set(data)) == 5
    widths = [int.from_bytes(base64.b64decode(d)[16:20], "big") for d in data]  # PNG IHDR width
    assert widths == sorted(widths)  # in the page's order (the figures were made wider one by one)


def test_table_selects_columns_and_lets_long_headers_break():
    from rtsa.report.document import table_html

    df = pd.DataFrame({"shoulder_id": ["G01"], "cor_medial_mm_error": [1.23456], "edits": ["[...]"]})
    html = table_html(df, columns=["shoulder_id", "cor_medial_mm_error"], rename={"cor_medial_mm_error": "cor_medial"})
    assert "cor_<wbr>medial" in html and "shoulder_<wbr>id" in html and "1.235" in html
    assert "edits" not in html
    with pytest.raises(ReportError, match="lacks column"):
        table_html(df, columns=["nope"])


def test_print_column_widths_follow_the_text():
    """The fixed print layout's column widths (rtsa.report.document.column_widths): in proportion
    to the longest line when a table fits on one line; otherwise a column of short texts keeps
    room for them and the long text takes the rest."""
    from rtsa.report.document import column_widths, text_em

    w = column_widths(["a", "b"], [["x" * 10], ["x" * 30]], line_em=66)
    assert abs(sum(w) - 100) < 0.5 and w[1] > 2.5 * w[0]
    long_text = ["Starting from neutral position, humerus abducted to 90 deg in the coronal plane; elbow fully extended"] * 3
    numbers = [["154"], ["157.001"], ["abduction"]]
    w = column_widths(["description", "x_max", "arm_elevation_max_deg", "motion"], [long_text] + numbers, line_em=30)
    assert abs(sum(w) - 100) < 0.5 and w[0] == max(w)
    for share, cells in zip(w[1:], numbers):  # each short column at least as wide as its text
        assert share / 100 * 30 >= text_em(cells[0])
    # more words than the line holds: the short column keeps its text's width, the long words share the rest
    w = column_widths(["id", "name", "other"], [["G01"], ["a" * 40], ["b" * 40]], line_em=12)
    assert w[0] / 100 * 12 >= text_em("G01") and w[1] == w[2]


def test_render_writes_the_pdf_and_the_same_html(tmp_path):
    """render: the PDF links the downscaled RGB copies, the HTML embeds the same bytes as
    build_html (with one and with two processes)."""
    pytest.importorskip("weasyprint")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from rtsa.report.document import build_page, render

    figs = tmp_path / "results" / "figures"
    figs.mkdir(parents=True)
    (tmp_path / "captions").mkdir()
    for i in range(3):
        fig, ax = plt.subplots(figsize=(3 + i, 2))
        ax.plot([0, 1], [0, i])
        fig.savefig(figs / f"fig9{i}_extra.png", dpi=300)  # wider than the embedded copy: downscaled
        plt.close(fig)
    notes = Table("t.tsv", "shoulder's note", {"shoulder_id": STR, "note": STR})
    notes.under(tmp_path).write(pd.DataFrame({"shoulder_id": ["G01", "G02"], "note": ["a long sentence of text " * 4, "short"]}))
    kw = dict(root=tmp_path, report_dir=tmp_path / "captions", schema_dir=ROOT / "config" / "schema",
              provenance=collect_provenance({}, root=tmp_path, raw_inputs=[tmp_path / notes], depth=2),
              tables={"x.NOTES": notes})
    spec = {"title": "T", "chapters": [{"id": "c", "title": "C", "tables": [{"title": "Tab", "file": "x.NOTES"}]}]}
    expected = build_html(spec, {}, **kw)
    page, embeds = build_page(spec, {}, **kw)
    assert len(embeds) == 3 and page.count("rtsa-embed:") == 3
    assert "<colgroup>" in page  # the print layout's column widths
    for workers in (1, 2):
        pdf = tmp_path / f"d{workers}.pdf"
        assert render(page, embeds, pdf_path=pdf, workers=workers) == expected
        assert pdf.read_bytes()[:5] == b"%PDF-" and pdf.stat().st_size > 10_000
    assert render(page, embeds, workers=2) == expected  # no PDF


@pytest.mark.parametrize("workers", [1, 2])
def test_an_unreadable_figure_is_an_error_naming_it(tmp_path, workers):
    """A figure file that is not an image stops the document with its name (with and without the
    PDF, in one process and in two), and no process making the copies is left behind."""
    import multiprocessing

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from rtsa.report.document import build_page, render

    figs = tmp_path / "results" / "figures"
    figs.mkdir(parents=True)
    (tmp_path / "captions").mkdir()
    for i in range(3):
        fig, ax = plt.subplots(figsize=(2, 2))
        ax.plot([0, 1], [0, i])
        fig.savefig(figs / f"fig9{i}_extra.png")
        plt.close(fig)
    (figs / "fig91_extra.png").write_bytes(b"not a PNG at all")
    kw = dict(root=tmp_path, report_dir=tmp_path / "captions", schema_dir=ROOT / "config" / "schema",
              provenance=collect_provenance({}, root=tmp_path, raw_inputs=[], depth=2))
    with pytest.raises(ReportError, match="fig91_extra.png"):
        build_html({"title": "T", "chapters": []}, {}, workers=workers, **kw)
    if importlib.util.find_spec("weasyprint"):
        page, embeds = build_page({"title": "T", "chapters": []}, {}, **kw)
        with pytest.raises(ReportError, match="fig91_extra.png"):
            render(page, embeds, pdf_path=tmp_path / "d.pdf", workers=workers)
        assert not (tmp_path / "d.pdf").exists()
    assert not multiprocessing.active_children()


def test_the_html_copy_is_the_quantised_image_exactly():
    """The HTML's 256-colour copy (zlib at its default level) decodes to the quantised image:
    the same palette and the same index of every pixel."""
    import io

    import numpy as np
    from PIL import Image

    from rtsa.report.document import _palette_png

    rng = np.random.default_rng(3)
    rgb = Image.fromarray(rng.integers(0, 256, size=(60, 90, 3), dtype=np.uint8), "RGB")
    want = rgb.quantize(colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    got = Image.open(io.BytesIO(_palette_png(rgb)))
    assert got.mode == "P" and got.size == want.size
    assert np.array_equal(np.asarray(got), np.asarray(want)) and got.getpalette() == want.getpalette()


# --------------------------------------------------------------------------- the tables as the reader sees them


def _page_lines(page_html: str):
    """WeasyPrint's layout of a page: per printed page its text lines and its links."""
    weasyprint = pytest.importorskip("weasyprint")
    from weasyprint.formatting_structure import boxes

    def lines(box, out):
        if isinstance(box, boxes.LineBox):
            out.append("".join(b.text for b in box.descendants() if isinstance(b, boxes.TextBox)).replace("\u200b", ""))
            return out
        for child in getattr(box, "children", []):
            lines(child, out)
        return out

    doc = weasyprint.HTML(string=page_html).render()
    return [(lines(p._page_box, []), p.links) for p in doc.pages]


def _numbered_spec(tmp_path):
    _results(tmp_path)
    spec = {"title": "T", "chapters": [
        {"id": "one", "title": "One", "requires": ["x.STATS"], "parameters": ["report.pdf"],
         "tables": [{"title": "Tab. 8 Motions", "file": "x.STATS"}, {"title": "Statistics", "file": "x.STATS"}]},
        {"id": "two", "title": "Two", "tables": [{"title": "Tab. 10. Segment masses", "file": "x.STATS"},
                                                  {"title": "More statistics", "file": "x.STATS"}]}]}
    prov = collect_provenance({}, root=tmp_path, raw_inputs=[(tmp_path / STATS).parent], depth=2)
    return build_html(spec, {"report": {"pdf": False}}, root=tmp_path, report_dir=tmp_path,
                      schema_dir=ROOT / "config" / "schema", provenance=prov, tables=TABLES)


def test_every_table_is_numbered_the_thesis_tables_by_their_thesis_number(tmp_path):
    """Each <table> of the page has a heading "Table N." before it: a thesis table (a spec title
    "Tab. N ...") its thesis number, every other table A1, A2, ... in document order (parameters,
    results, provenance), so that no two share a number."""
    import re

    page = _numbered_spec(tmp_path)
    labels = re.findall(r'<h3 class="table-title" id="table-([^"]+)"><span class="table-number">Table \1\.</span>', page)
    assert len(labels) == page.count("<table") and len(set(labels)) == len(labels)
    assert '<span class="table-number">Table 8.</span> Motions</h3>' in page
    assert '<span class="table-number">Table 10.</span> Segment masses</h3>' in page  # the thesis's number alone
    others = [x for x in labels if x not in ("8", "10")]
    # 7: no benchmark files (no run-time table), no defaults given (no settings table); the config files table
    assert others == [f"A{i}" for i in range(1, len(others) + 1)] and len(others) == 7
    assert re.search(r"Table A1\.</span> Parameters used", page) and re.search(r"Table A2\.</span> Statistics<", page)
    # each heading is followed by its table, before the next heading
    before, *blocks = page.split('<h3 class="table-title"')
    assert "<table" not in before and all(block.count("<table") == 1 for block in blocks)


def test_the_thesis_tables_of_the_specification_keep_their_numbers_once_each():
    import yaml

    from rtsa.report.document import table_number

    spec = yaml.safe_load((ROOT / "workflow/report/dissertation.yaml").read_text())
    titles = [t["title"] for ch in spec["chapters"] for t in ch.get("tables", [])]
    numbers = [table_number(t)[0] for t in titles]
    thesis = [n for n in numbers if n]
    assert thesis and len(set(thesis)) == len(thesis)
    assert [t for t, n in zip(titles, numbers) if n is None and t.lstrip().startswith("Tab")] == []
    assert table_number("Tab. 2 Virtual surgeries") == ("2", "Virtual surgeries")


def test_whole_numbers_are_printed_without_decimals():
    """A column the contract declares INT or NUMBER whose values are whole (a count read as float
    because a cell is blank) is printed without decimals; a FLOAT column of whole values, or a
    NUMBER column of fractions, keeps its decimals."""
    import numpy as np

    from rtsa.io import INT, NUMBER
    from rtsa.report.document import table_html

    df = pd.DataFrame({"n": [288.0, np.nan], "frames": [10.0, 12.0], "df1": [2.0, 3.0], "mean": [1.5, 2.25],
                       "count": [3, 4]})
    html = table_html(df, dtypes={"n": NUMBER, "frames": INT, "df1": FLOAT, "mean": NUMBER, "count": INT})
    assert "<td>288</td>" in html and "288.000" not in html and "<td>–</td>" in html
    assert "<td>10</td>" in html and "<td>12</td>" in html
    assert "<td>2.000</td>" in html and "<td>1.500</td>" in html and "<td>2.250</td>" in html and "<td>3</td>" in html
    assert "<td>288.000</td>" in table_html(df)  # without a contract: as before


def test_the_pdf_has_page_numbers_in_the_footer_and_the_contents(tmp_path):
    page = _numbered_spec(tmp_path)
    pages = _page_lines(page)
    n = len(pages)
    assert n >= 2
    for i, (lines, _) in enumerate(pages, start=1):
        assert lines[-1] == f"{i} / {n}", lines[-3:]  # the footer's margin box comes last
    contents = pages[0][0]
    two = next(line for line in contents if line.startswith("Two"))
    where = next(i for i, (lines, _) in enumerate(pages, start=1) if any(line.startswith("2. Two") for line in lines))
    assert two.rstrip().endswith(f" {where}") and ". ." in two  # the chapter's page, after a leader


def test_the_vector_pdf_links_point_to_the_figures_beside_the_document(tmp_path):
    """The HTML (and the PDF beside it) is in results/report/, the figures in results/figures/:
    the link is ../figures/<stem>.pdf, a file that exists from the document's folder."""
    import re

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from rtsa.report.targets import HTML

    figs = tmp_path / "results" / "figures"
    figs.mkdir(parents=True)
    fig, ax = plt.subplots()
    for fmt_ in ("png", "pdf"):
        fig.savefig(figs / f"fig99_extra.{fmt_}")
    plt.close(fig)
    (tmp_path / "captions").mkdir()
    page = build_html({"title": "T", "chapters": []}, {}, root=tmp_path, report_dir=tmp_path / "captions",
                      schema_dir=ROOT / "config" / "schema",
                      provenance=collect_provenance({}, root=tmp_path, raw_inputs=[], depth=2))
    links = re.findall(r'<a class="vector-pdf" href="([^"]+)">\[vector PDF\]</a>', page)
    assert links == ["../figures/fig99_extra.pdf"]
    assert ((tmp_path / HTML).parent / links[0]).resolve() == (figs / "fig99_extra.pdf").resolve()
    # the PDF keeps the same relative link (it is written beside the HTML)
    assert ("external", "../figures/fig99_extra.pdf") in {link[:2] for _, page_links in _page_lines(page) for link in page_links}


def test_table_cells_break_between_words_never_inside_one(tmp_path):
    """Cells may break at spaces and after underscores and slashes (<wbr>), never inside a word or
    with a hyphen; a token too long for any column (a SHA-256) alone may break anywhere."""
    import re

    from rtsa.report.document import table_html
    from rtsa.report.targets import TEMPLATE

    digest = "0123456789abcdef" * 4
    df = pd.DataFrame({"state": ["musculoskeletal_model_state"], "file": ["results/msk/joint_loads.tsv"],
                       "sha256": [digest], "note": ["an unremarkable sentence"]})
    html = table_html(df)
    assert "<td>musculoskeletal_<wbr>model_<wbr>state</td>" in html
    assert "<td>results/<wbr>msk/<wbr>joint_<wbr>loads.tsv</td>" in html
    assert f'<td class="long-id">{digest}</td>' in html and "<td>an unremarkable sentence</td>" in html
    css = Path(TEMPLATE).read_text()
    assert "break-all" not in css and "hyphens: manual" in css
    assert re.search(r"table\.data td, [^{]*\{ hyphens: manual; overflow-wrap: normal; word-break: normal; \}", css)
    # laid out in a narrow column, the identifier breaks only after its underscores
    narrow = ('<html><head><style>td { hyphens: manual; overflow-wrap: normal; word-break: normal; } '
              'td.long-id { overflow-wrap: anywhere; } table { table-layout: fixed; width: 9em; }</style></head>'
              f'<body><table><tr><td>{html.split("<td>")[1].split("</td>")[0]}</td></tr></table></body></html>')
    lines = _page_lines(narrow)[0][0]
    assert len(lines) >= 2 and "".join(lines) == "musculoskeletal_model_state"
    assert all(line.endswith("_") for line in lines[:-1]), lines


def _data_page(tmp_path, config):
    """A one-chapter document (the cohort chapter) built with ``config``."""
    _results(tmp_path)
    (tmp_path / "captions").mkdir(exist_ok=True)
    spec = {"title": "T", "chapters": [{"id": "cohort", "title": "Cohort", "requires": ["x.STATS"],
                                        "sentences": [{"file": "x.STATS"}]},
                                       {"id": "msk", "title": "Load", "requires": ["x.STATS"]}]}
    prov = collect_provenance({"a": 1}, root=tmp_path, raw_inputs=[], depth=2)
    return build_html(spec, config, root=tmp_path, report_dir=tmp_path / "captions",
                      schema_dir=ROOT / "config" / "schema", provenance=prov, tables=TABLES)


def _statements(page: str) -> str:
    """The title page's data paragraph and the chapters' data lines."""
    import re

    return " ".join(re.findall(r'class="data-source">(.*?)</(?:div|p)>', page, flags=re.S))


def test_a_demo_run_says_its_numbers_are_the_generated_demo(tmp_path):
    from conftest import load_config

    page = _data_page(tmp_path, load_config())
    said = _statements(page)
    assert "generated demo cohort with known truth" in said
    assert said.count("Data of this chapter") == 2  # the cohort chapter and the load chapter
    assert "not clinical findings" in said and "OpenSim shoulder model" in said


def test_a_real_data_run_names_its_sheet_and_checksum_and_never_says_demo(tmp_path):
    import hashlib

    from conftest import load_config

    cfg = load_config()
    for section, text in (("magnification", "image_id\tfile\nR1\tr1.dcm\n"), ("geometry", "shoulder_id\nS1\n")):
        sheet = tmp_path / f"{section}.tsv"
        sheet.write_text(text)
        cfg["data"][section]["sheet"] = f"{section}.tsv"  # relative to the working directory
    page = _data_page(tmp_path, cfg)
    said = _statements(page)
    digest = hashlib.sha256((tmp_path / "geometry.tsv").read_bytes()).hexdigest()
    assert f"the study's sheet geometry.tsv (SHA-256 {digest})" in said
    assert "demo" not in said.lower() and str(tmp_path) not in page
