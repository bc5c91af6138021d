"""A check of the built document: what a reader could not trust or cite (docs/report.md, "The
document check").

:func:`html_problems` reads the HTML: no absolute path of a machine in the text, no whole-number
column (a contract's ``INT``) printed with decimals, every figure and table numbered, every row of
a published-findings table with its basis and the rule that judged it. :func:`layout_problems`
lays the page out as the PDF is (WeasyPrint) and finds figures that a page break splits or cuts:
a figure on two pages, or an image that runs past the bottom of its page.
"""

from __future__ import annotations

import html as html_lib
import re
from collections.abc import Iterable, Mapping

from rtsa.io import INT

# an absolute path of a machine: a POSIX root folder or a drive letter, followed by a folder
ABSOLUTE = re.compile(r"(?<![\w.:/~-])(?:/(?:home|tmp|work|Users|root|mnt|var|opt|srv|private|scratch)/[\w.-]+"
                      r"|[A-Z]:\\[\w.-]+)")
DECIMALS = re.compile(r"^-?\d+\.\d+$")
TABLE = re.compile(r"<table\b[^>]*>(.*?)</table>", re.S)
ROW = re.compile(r"<tr\b[^>]*>(.*?)</tr>", re.S)
CELL = re.compile(r"<t([hd])\b[^>]*>(.*?)</t[hd]>", re.S)
TAG = re.compile(r"<[^>]+>")


def _text(fragment: str) -> str:
    return html_lib.unescape(TAG.sub("", fragment)).strip()


def tables_of(page: str) -> list[tuple[str, list[str], list[list[str]]]]:
    """Each table of the page: the text before it since the previous table (its title), its header
    cells and its body rows (cell texts)."""
    out, last = [], 0
    for m in TABLE.finditer(page):
        before = page[last:m.start()]
        last = m.end()
        header, rows = [], []
        for r in ROW.finditer(m.group(1)):
            cells = CELL.findall(r.group(1))
            if cells and all(kind == "h" for kind, _ in cells) and not header:
                header = [_text(c) for _, c in cells]
            else:
                rows.append([_text(c) for _, c in cells])
        out.append((before, header, rows))
    return out


def visible_text(page: str) -> str:
    """The page's text without its tags, styles and embedded images."""
    page = re.sub(r"<style\b.*?</style>", "", page, flags=re.S)
    page = re.sub(r'src="data:[^"]*"', "", page)
    return html_lib.unescape(TAG.sub(" ", page))


def whole_number_columns(contracts: Mapping) -> set[str]:
    """Column names every contract that has them declares ``INT`` (counts: n, frames, ...)."""
    kinds: dict[str, set] = {}
    for table in contracts.values():
        for column, dtype in table.dtypes.items():
            kinds.setdefault(str(column), set()).add(dtype)
    return {c for c, ds in kinds.items() if ds == {INT}}


def html_problems(page: str, *, contracts: Mapping | None = None, forbidden: Iterable[str] = ()) -> list[str]:
    """What the built HTML gets wrong, one sentence each (empty: none). ``contracts``: the table
    contracts by name (default every stage's), for the whole-number columns; ``forbidden``: strings
    that must not appear in the text (the working directory of the run)."""
    if contracts is None:
        from rtsa.report.tables import contracts as all_contracts

        contracts = all_contracts()
    problems = []
    text = visible_text(page)
    for m in ABSOLUTE.finditer(text):
        problems.append(f"an absolute path in the text: {m.group(0)!r}")
    for s in forbidden:
        if s and s in text:
            problems.append(f"the run's folder {s!r} in the text")
    ints = whole_number_columns(contracts)
    for i, (before, header, rows) in enumerate(tables_of(page), 1):
        # the title: the last heading between the previous table and this one
        heading = re.findall(r"<h3\b[^>]*>(.*?)</h3>", before, flags=re.S)
        title = _text(heading[-1]) if heading else ""
        if not heading:
            problems.append(f"table {i} (header {header[:3]}) has no numbered title")
        elif not re.match(r"Table [A-Z]?\d+\.", title):
            problems.append(f"table {i} ({title[:60]!r}) has no number")
        for j, col in enumerate(header):
            name = col.replace("\u200b", "")
            if name in ints:
                bad = [r[j] for r in rows if j < len(r) and DECIMALS.match(r[j])]
                if bad:
                    problems.append(f"table {i} ({title[:40]!r}): whole-number column {name!r} printed with "
                                    f"decimals ({bad[0]})")
        if "agrees" in header:
            for need in ("basis", "rule"):
                if need not in header:
                    problems.append(f"table {i} ({title[:40]!r}): a comparison without the column {need!r}")
                    continue
                k = header.index(need)
                empty = sum(1 for r in rows if k >= len(r) or r[k] in ("", "–"))
                if empty:
                    problems.append(f"table {i} ({title[:40]!r}): {empty} comparison rows without a {need}")
    for m in re.finditer(r"<figure\b[^>]*>(.*?)</figure>", page, flags=re.S):
        cap = re.search(r"<figcaption>(.*?)</figcaption>", m.group(1), flags=re.S)
        if cap is None or not re.match(r"\s*<b>Fig\. [A-Z]?\d+", cap.group(1)):
            problems.append(f"a figure without a number: {_text(m.group(0))[:60]!r}")
    galleries = re.findall(r'<div class="gallery-figure"[^>]*>(.*?)<!-- /gallery-figure -->', page, flags=re.S)
    for g in galleries:
        if not re.search(r'class="gallery-caption"><b>Fig\. [A-Z]?\d+</b> \S', g):
            problems.append("a gallery without a numbered caption")
    rest = re.sub(r"<figure\b.*?</figure>", "", page, flags=re.S)
    rest = re.sub(r'<div class="gallery-figure".*?<!-- /gallery-figure -->', "", rest, flags=re.S)
    n_loose = len(re.findall(r"<img\b", rest))
    if n_loose:
        problems.append(f"{n_loose} images outside a numbered figure")
    return problems


def _boxes(box):
    yield box
    for child in getattr(box, "children", None) or []:
        yield from _boxes(child)


def layout_problems(page: str) -> list[str]:
    """Figures a page break splits or cuts in the PDF's layout (WeasyPrint): a ``<figure>`` on more
    than one page, an image on more than one page, or an image whose bottom is below its page's
    content area or starts above its top (the part of an image a break cut off)."""
    import weasyprint

    doc = weasyprint.HTML(string=page).render()
    on_pages: dict[str, set[int]] = {}
    problems = []
    for n, p in enumerate(doc.pages, 1):
        pb = p._page_box
        top = pb.content_box_y()
        bottom = top + pb.height
        for box in _boxes(pb):
            el = getattr(box, "element", None)
            if el is None:
                continue
            if box.element_tag == "figure":
                on_pages.setdefault(f"figure {el.get('id') or id(el)!r}", set()).add(n)
            if box.element_tag == "img":
                on_pages.setdefault(f"the image {el.get('alt') or id(el)!r}", set()).add(n)
            if box.element_tag == "img" and box.position_y + box.margin_height() > bottom + 1.0:
                problems.append(f"page {n}: the image {el.get('alt')!r} runs past the bottom of the page")
            if box.element_tag == "img" and box.position_y < top - 1.0:  # the rest of an image cut at the break
                problems.append(f"page {n}: the image {el.get('alt')!r} starts above the top of the page (cut)")
    for fig, pages in on_pages.items():
        if len(pages) > 1:
            problems.append(f"{fig} is split over pages {sorted(pages)}")
    return problems
