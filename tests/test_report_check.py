"""The document check (rtsa.report.document_check): each kind of problem it looks for is found in a page
that has it and not in one that does not."""

from __future__ import annotations

import base64
import io

from rtsa.io import INT, STR, Table
from rtsa.report.document_check import html_problems, layout_problems

CONTRACTS = {"x.T": Table("results/x/t.tsv", "test", {"name": STR, "n": INT})}
GOOD_TABLE = ('<h3 class="table-title" id="table-A1"><span class="table-number">Table A1.</span> Counts</h3>'
              '<table class="data"><thead><tr><th>name</th><th>n</th></tr></thead>'
              '<tbody><tr><td>a</td><td>288</td></tr></tbody></table>')
COMPARISON = ('<h3 class="table-title" id="table-A2"><span class="table-number">Table A2.</span> Findings</h3>'
              '<table class="data"><thead><tr><th>finding</th><th>agrees</th>{extra}</tr></thead>'
              '<tbody><tr><td>f</td><td>yes</td>{cells}</tr></tbody></table>')


def _page(body: str) -> str:
    return f"<html><body>{body}</body></html>"


def test_a_clean_page_has_no_problems():
    page = _page(GOOD_TABLE + COMPARISON.format(extra="<th>basis</th><th>rule</th>",
                                                cells="<td>abd01, peak</td><td>within 25 %</td>"))
    assert html_problems(page, contracts=CONTRACTS) == []


def test_each_problem_is_found():
    page = _page(GOOD_TABLE.replace("288", "288.000")
                 + "<p>read from /home/someone/study/sheet.tsv</p>"
                 + '<table class="data"><thead><tr><th>name</th></tr></thead><tbody><tr><td>b</td></tr></tbody></table>'
                 + COMPARISON.format(extra="<th>basis</th>", cells="<td>–</td>")
                 + '<figure id="f"><img class="figure" alt="f" src="x.png"><figcaption>no number</figcaption></figure>'
                 + '<img alt="loose" src="y.png">')
    problems = " | ".join(html_problems(page, contracts=CONTRACTS, forbidden=["/run/folder"]))
    assert "whole-number column 'n' printed with decimals (288.000)" in problems
    assert "absolute path" in problems and "/home/someone" in problems
    assert "has no numbered title" in problems
    assert "without the column 'rule'" in problems and "1 comparison rows without a basis" in problems
    assert "a figure without a number" in problems and "1 images outside a numbered figure" in problems


def _png(height_px: int) -> str:
    from PIL import Image

    buf = io.BytesIO()
    Image.new("RGB", (40, height_px), "white").save(buf, format="PNG")
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()


def test_an_image_cut_by_a_page_break_is_found():
    # an image taller than the page's content area (972 px of A4 at 96 px/in, 75 px margins) runs
    # past its bottom; four figures of 400 px each keep whole, one or two per page
    cut = _page(f'<figure id="tall"><img class="figure" alt="tall" src="{_png(1500)}" style="height: 1500px">'
                "<figcaption><b>Fig. 1</b> c</figcaption></figure>")
    assert any("'tall' runs past the bottom" in p for p in layout_problems(cut)), layout_problems(cut)
    tall = _png(400)
    whole = _page("".join(f'<figure id="f{i}"><img class="figure" alt="f{i}" src="{tall}" style="height: 400px">'
                          f"<figcaption><b>Fig. {i}</b> c</figcaption></figure>" for i in range(4)))
    assert layout_problems(whole) == []
