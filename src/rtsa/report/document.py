"""Build the dissertation HTML from a chapter specification, the config and the results.

The specification (``workflow/report/dissertation.yaml``) lists per chapter the tables it
needs, a methods text template, the config parameters to show, the exclusion flow, the
result sentences, tables and figures. A table is named by its contract (``magnification.ICC``:
:mod:`rtsa.report.tables`), never by a path, and read with the contract's dtypes. Templates
reach numbers only through ``cfg(key)`` (the effective config) and ``value(table, column,
**match)`` (a results table), so a template holds no literal result. A chapter whose required
tables are missing is replaced by a statement of what is missing; the rest of the document
still builds.
"""

from __future__ import annotations

import base64
import html
import io
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace

import jinja2
import pandas as pd
import yaml
from docutils.core import publish_parts

from rtsa.figures import registry as figure_registry
from rtsa.io import INT, NUMBER, Table
from rtsa.report import datasource
from rtsa.report.tables import UnknownTableError, resolve
from rtsa.report.targets import DIR as DOCUMENT_DIR, TEMPLATES

FIG_NUMBER = re.compile(r"^fig(\d+)_")
# a table of the thesis: its spec title starts with the thesis's number ("Tab. 2 Virtual surgeries ...")
THESIS_TABLE = re.compile(r"^\s*Tab\.\s*(\d+)\.?\s+")


class ReportError(ValueError):
    pass


# ------------------------------------------------------------------------------------------
# values from the config, the schema and the results
# ------------------------------------------------------------------------------------------


def cfg_value(config: Mapping, dotted: str):
    node = config
    for part in dotted.split("."):
        if not isinstance(node, Mapping) or part not in node:
            raise ReportError(f"config has no key {dotted!r}")
        node = node[part]
    return node


def schema_description(schema_dir: str | Path, dotted: str) -> str:
    """Description of a config key from config/schema (the top schema or a section's own)."""
    schema_dir = Path(schema_dir)
    parts = dotted.split(".")
    candidates = []
    if len(parts) >= 2 and parts[0] in ("demo", "data"):
        candidates.append((schema_dir / f"{parts[0]}_{parts[1]}.schema.yaml", parts[2:]))
    candidates.append((schema_dir / f"{parts[0]}.schema.yaml", parts[1:]))
    candidates.append((schema_dir / "config.schema.yaml", parts))
    for path, rest in candidates:
        if not path.is_file():
            continue
        node = yaml.safe_load(path.read_text())
        for part in rest:
            node = (node.get("properties") or {}).get(part) if isinstance(node, Mapping) else None
            if node is None:
                break
        if isinstance(node, Mapping) and node.get("description"):
            return str(node["description"])
    return ""


# the document's cells as written: only an empty cell is missing ("NA" in a text column is text)
READ_NA = {"keep_default_na": False, "na_values": [""]}


def fmt(x, digits: int = 2) -> str:
    if isinstance(x, bool) or x is None:
        return str(x)
    if isinstance(x, (int,)) or (isinstance(x, float) and float(x).is_integer() and abs(x) < 1e6 and digits == 0):
        return str(int(x))
    if isinstance(x, float):
        if pd.isna(x):
            return "–"
        return f"{x:.{digits}f}"
    return str(x)


@dataclass
class Context:
    config: Mapping
    root: Path  # working directory: results/ paths are relative to it
    report_dir: Path  # workflow/report (captions)
    schema_dir: Path
    used_files: set = field(default_factory=set)
    used_figures: set = field(default_factory=set)
    expected_figures: set | None = None  # stems the workflow was configured to make (None = unknown)
    # results files the workflow registered for this configuration (None = unknown); a chapter's
    # required file that exists on disk but is not registered is left over from another
    # configuration and is not reported as a result
    registered: set | None = None
    embeds: list = field(default_factory=list)  # (PNG path, embedded width) per <img>, filled in by render
    copies: "ImageCopies | None" = None  # given: the embedded copies are started as the images are met
    # table name -> contract (rtsa.report.tables.contracts(): every stage's; None = that registry)
    tables: Mapping | None = None

    def path(self, rel: str) -> Path:
        return self.root / rel

    def contract(self, name: str) -> Table:
        """The table a name of the specification names (``magnification.ICC``); an unknown name
        is a ReportError naming it."""
        try:
            return resolve(name, self.tables)
        except UnknownTableError as exc:
            raise ReportError(str(exc)) from None

    def table_path(self, name: str) -> str:
        """The path of a named table (relative to the working directory), for a text that cites it."""
        return str(self.contract(name))

    def exists(self, name: str) -> bool:
        return self.path(self.contract(name)).is_file()

    def table(self, name: str) -> pd.DataFrame:
        t = self.contract(name)
        p = self.path(t)
        if not p.is_file():
            raise ReportError(f"results file {t} is missing")
        self.used_files.add(str(t))
        return t.read(p, **READ_NA)

    def value(self, table: str, column: str, /, digits: int | None = None, **match):
        """One cell of a named table: the row ``match`` selects (column = value; ``name=`` is a
        column too)."""
        df = self.table(table)
        for key, want in match.items():
            df = df[df[key].astype(str) == str(want)]
        if len(df) != 1:
            raise ReportError(f"{self.contract(table)}: {len(df)} rows match {match}, expected one")
        v = df[column].iloc[0]
        if digits is not None:
            return fmt(float(v), digits)
        return v.item() if hasattr(v, "item") else v

    def n_rows(self, table: str, /, **match) -> int:
        df = self.table(table)
        for key, want in match.items():
            df = df[df[key].astype(str) == str(want)]
        return int(len(df))


def _env() -> jinja2.Environment:
    return jinja2.Environment(undefined=jinja2.StrictUndefined, autoescape=False, keep_trailing_newline=True)


def render_text(template: str, ctx: Context) -> str:
    """Render a template string with cfg()/value()/n_rows()/path() and the config as `config`."""
    t = _env().from_string(template)
    out = t.render(
        cfg=lambda k: cfg_value(ctx.config, k),
        value=ctx.value,
        n_rows=ctx.n_rows,
        path=ctx.table_path,
        fmt=fmt,
        config=ctx.config,
        snakemake=SimpleNamespace(config=ctx.config),
    )
    if "{{" in out or "{%" in out:
        raise ReportError("an unfilled placeholder remains in a rendered text")
    return out


def rst_to_html(text: str) -> str:
    parts = publish_parts(text, writer="html", settings_overrides={"report_level": 5, "halt_level": 5})
    return parts["body"]


# ------------------------------------------------------------------------------------------
# blocks
# ------------------------------------------------------------------------------------------


def figure_number(stem: str) -> str | None:
    m = FIG_NUMBER.match(stem)
    return m.group(1) if m else None


def caption_file(report_dir: Path, stem: str) -> Path | None:
    number = figure_number(stem)
    for name in (f"{stem}.rst", f"fig{number}.rst" if number else None):
        if name and (report_dir / name).is_file():
            return report_dir / name
    if number:
        hits = sorted(report_dir.glob(f"fig{number}*.rst"))
        if hits:
            return hits[0]
    return None


EMBED_WIDTH_PX = {"figure": 1400, "thumb": 700}  # embedded copies; the full-resolution files stay beside


def _scaled(path: Path, max_width: int):
    """The PNG as an RGB image, downscaled to ``max_width`` pixels for embedding."""
    from PIL import Image

    with Image.open(path) as im:
        im = im.convert("RGB")
        if im.width > max_width:
            im = im.resize((max_width, round(im.height * max_width / im.width)), Image.LANCZOS)
        return im


def _scaled_or_error(path, max_width: int):
    """:func:`_scaled`, a file that is not a readable image a ReportError naming it."""
    try:
        return _scaled(Path(path), max_width)
    except (OSError, ValueError) as exc:  # PIL.UnidentifiedImageError is an OSError
        raise ReportError(f"cannot embed the image {path}: {type(exc).__name__}: {exc}") from exc


def _palette_png(im) -> bytes:
    """The HTML's copy: a 256-colour palette is lossless to the eye for line plots and 3-5 times
    smaller than RGB. zlib's default level: ``optimize=True`` (level 9) took 5 times the CPU
    (4.2 s against 0.8 s for the document's 80 images) for 2.6 % fewer bytes, the same pixels."""
    from PIL import Image

    small = im.quantize(colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    buf = io.BytesIO()
    small.save(buf, format="PNG", compress_level=6)
    return buf.getvalue()


def _palette_data(im) -> str:
    return base64.b64encode(_palette_png(im)).decode()


def _rgb_png(im) -> bytes:
    """The PDF's copy: the downscaled RGB image as a PNG (fast zlib level: WeasyPrint decodes it
    once and encodes the pixels again for the PDF, and takes an RGB PNG as it is, while a palette
    PNG it would re-encode twice)."""
    buf = io.BytesIO()
    im.save(buf, format="PNG", compress_level=1)
    return buf.getvalue()


_EMBED = re.compile(r'src="rtsa-embed:(\d+)"')


def _img(ctx: Context, path: Path, alt: str, css: str = "figure") -> str:
    """An <img> whose data :func:`render` fills in once the page is built; with ``ctx.copies``
    (an :class:`ImageCopies`) the copies are started as soon as the image is met."""
    ctx.embeds.append((Path(path), EMBED_WIDTH_PX.get(css, 1400)))
    if ctx.copies is not None:
        ctx.copies.add(*ctx.embeds[-1])
    return f'<img class="{css}" alt="{html.escape(alt)}" src="rtsa-embed:{len(ctx.embeds) - 1}">'


def _copy_worker(tasks, results, pdf: bool) -> None:
    """One process of :class:`ImageCopies`: each image it takes is read and downscaled once; with
    a PDF its RGB copy goes back at once and the HTML's palette copies of the images it holds
    follow when no image is left (so that the PDF's copies come first), else each image's palette
    copy goes back at once."""
    held, where = [], None
    try:
        while (task := tasks.get()) is not None:
            i, where, width = task
            im = _scaled_or_error(where, width)
            if pdf:
                results.put(("pdf", i, _rgb_png(im)))
                held.append((i, where, im))
            else:
                results.put(("html", i, _palette_data(im)))
        for i, where, im in held:
            results.put(("html", i, _palette_data(im)))
    except Exception as exc:  # reported by the main process
        results.put(("error", where, str(exc) if isinstance(exc, ReportError) else
                     f"cannot embed the image {where}: {type(exc).__name__}: {exc}"))


class ImageCopies:
    """The embedded copies of a page's PNGs, each read and downscaled once: an RGB PNG for the
    PDF (:meth:`pdf_png`, WeasyPrint's url fetcher) and the 256-colour PNG of the HTML
    (:meth:`html_data`). With ``workers`` > 1 the work runs in ``workers`` processes, started by
    the first :meth:`add` (while the rest of the page is built); the copies are the same bytes as
    in one process."""

    def __init__(self, workers: int = 1, *, pdf: bool = False):
        self.workers, self.pdf = max(1, int(workers)), bool(pdf)
        self.items: list[tuple[Path, int]] = []
        self._got: dict = {}
        self._held: dict = {}  # one process: the downscaled images kept for the palette copies
        self._procs: list = []
        self._ended = False  # the end of the images was sent
        self._complete = False  # every copy was received (the processes end by themselves)

    def add(self, path, width: int) -> int:
        self.items.append((Path(path), int(width)))
        if self.workers > 1:
            if not self._procs:
                import multiprocessing as mp

                self._tasks, self._results = mp.Queue(), mp.Queue()
                self._procs = [mp.Process(target=_copy_worker, args=(self._tasks, self._results, self.pdf), daemon=True)
                               for _ in range(self.workers)]
                for p in self._procs:
                    p.start()
            self._tasks.put((len(self.items) - 1, str(path), int(width)))
        return len(self.items) - 1

    def _wait(self, kind: str, i: int):
        import queue

        while (kind, i) not in self._got:
            try:
                what, j, value = self._results.get(timeout=2)
            except queue.Empty:
                if not all(p.is_alive() for p in self._procs):
                    raise ReportError("a process making the embedded image copies ended unexpectedly") from None
                continue
            if what == "error":
                raise ReportError(value)
            self._got[(what, j)] = value
        return self._got.pop((kind, i))

    def pdf_png(self, i: int) -> bytes:
        """The RGB PNG copy of image ``i`` (waits for it)."""
        if self._procs and self.pdf:
            return self._wait("pdf", i)
        im = self._held.get(i)
        if im is None:
            im = _scaled_or_error(*self.items[i])
        if not self._procs:
            self._held[i] = im
        return _rgb_png(im)

    def html_data(self) -> list[str]:
        """The base64 palette PNG of every image, in order (ends the processes)."""
        if not self._procs:
            held = [self._held.pop(i, None) for i in range(len(self.items))]
            return [_palette_data(_scaled_or_error(*item) if im is None else im) for im, item in zip(held, self.items)]
        if not self._ended:
            self._ended = True
            for _ in self._procs:
                self._tasks.put(None)
        data = [self._wait("html", i) for i in range(len(self.items))]
        self._complete = True
        self.close()
        return data

    def close(self) -> None:
        """End the processes (those still at work when a copy failed are stopped)."""
        for p in self._procs:
            if p.is_alive() and not self._complete:
                p.terminate()
            p.join()
        if self._procs:
            self._tasks.close()
            self._results.close()
        self._procs = []


def _fill(page: str, uris: list[str]) -> str:
    return _EMBED.sub(lambda m: f'src="{uris[int(m.group(1))]}"', page)


def _data_uri(data: str) -> str:
    return f"data:image/png;base64,{data}"


def render(page: str, embeds, *, pdf_path: str | Path | None = None, workers: int = 1) -> str:
    """The HTML of ``page`` (a page of :func:`build_page`) with its images embedded, and, given
    ``pdf_path``, its PDF. ``embeds``: the page's (PNG, width) list, or the :class:`ImageCopies`
    that build_page filled (already at work). Each image is read and downscaled once, in
    ``workers`` processes: the RGB copies go to WeasyPrint (in this process) as it asks for them,
    the HTML's 256-colour copies are made while it lays out the PDF."""
    copies = embeds if isinstance(embeds, ImageCopies) else None
    if copies is None:
        copies = ImageCopies(workers if len(embeds) > 1 else 1, pdf=pdf_path is not None)
        for path, width in embeds:
            copies.add(path, width)
    try:
        if pdf_path:
            write_pdf(page, pdf_path, images=copies.pdf_png)
        data = copies.html_data()
    finally:
        copies.close()
    return _fill(page, [_data_uri(d) for d in data])


def figure_block(ctx: Context, stem: str, figures_dir: str) -> dict:
    png = ctx.path(f"{figures_dir}/{stem}.png")
    pdf = ctx.path(f"{figures_dir}/{stem}.pdf")
    number = figure_number(stem)
    cap_path = caption_file(ctx.report_dir, stem)
    caption = ""
    if cap_path:
        # the caption files start with their number for `snakemake --report`; the document numbers itself
        text = re.sub(r"^\s*Fig\.\s*\d+\.?\s*", "", render_text(cap_path.read_text(), ctx))
        caption = rst_to_html(text)
    ctx.used_figures.add(stem)
    if not png.is_file():
        if ctx.expected_figures is not None and stem in ctx.expected_figures:
            raise ReportError(f"figure {stem} should exist but {png} is missing")
        return {"stem": stem, "number": number, "missing": True, "caption": caption}
    return {
        "stem": stem,
        "number": number,
        "missing": False,
        "img": _img(ctx, png, stem),
        # the link is relative to the document's folder (results/report/), where the HTML is read
        "pdf": Path(os.path.relpath(pdf.relative_to(ctx.root), DOCUMENT_DIR)).as_posix() if pdf.is_file() else None,
        "caption": caption,
    }


# The printed tables are laid out with `table-layout: fixed` (the print CSS of the template):
# WeasyPrint's automatic layout measures every cell's text twice (min- and max-content) and was
# about a third of the PDF's layout time. The column widths it would have found are estimated
# here from each column's text instead (widths in em of the table's font, by character class of
# DejaVu Sans), with the rule of CSS 2.1's automatic layout: columns in proportion to their
# longest line when everything fits on one line, otherwise each column its longest word plus the
# rest of the line shared in proportion to what it lacks.
# The A4 text width (210 - 2 x 16 mm = 504 pt) in em of the printed table fonts: table.data
# 0.62 x 12 pt, table.params 0.78 x 12 pt (a little less, for the cells' padding and borders).
TABLE_LINE_EM = {"data": 66.0, "params": 52.0}
MAX_WORD_EM = 13.0  # a longer word may break (the cells wrap anywhere) rather than widen its column
SHORT_EM = 7.0  # a cell text this short (codes, numbers) is not broken; headers break after underscores
CELL_PAD_EM = 0.8  # the cells' padding (3 px each side)
_EM = {**{c: 0.3 for c in " .,:;'!|ijl"}, **{c: 0.4 for c in "frt()[]{}"}, **{c: 0.64 for c in "0123456789"},
       **{chr(c): 0.7 for c in range(ord("A"), ord("Z") + 1)}, "m": 0.97, "w": 0.82, "M": 0.86, "W": 0.99, "%": 0.95}


def text_em(text: str) -> float:
    """Estimated width of ``text`` in em of DejaVu Sans (by character class; 0.61 em for the
    other letters)."""
    return sum(_EM.get(c, 0.61) for c in text)


def column_widths(headers, columns, line_em: float, mono_em=None) -> list[float]:
    """Per-cent widths of a table's columns from its header texts (bold; a header may break
    after an underscore) and its columns' cell texts; ``mono_em``: per column, None or the
    width of one character of its monospaced cells in em of the table's font."""
    mono_em = list(mono_em) if mono_em is not None else [None] * len(headers)
    lo, hi, short = [], [], []
    for header, cells, mono in zip(headers, columns, mono_em):
        header = str(header)
        texts = [str(c) for c in cells]
        width = text_em if mono is None else (lambda t, m=mono: m * len(t))
        cell = max((width(t) for t in texts), default=0.0)
        words = [width(w) for t in texts for w in t.split()] + [1.1 * text_em(w) for w in re.split(r"(?<=_)", header)]
        lo.append(max(min(MAX_WORD_EM, max(words, default=0.0)), min(cell, SHORT_EM)) + CELL_PAD_EM)
        hi.append(max(cell, 1.1 * text_em(header)) + CELL_PAD_EM)
        short.append(cell <= SHORT_EM)
    if not hi:
        return []
    if sum(hi) <= line_em:
        w = hi
    elif sum(lo) >= line_em:
        # too narrow for every column's longest word: the columns of short texts keep theirs and
        # the columns of long words (which may break anywhere) share the rest
        rest = line_em - sum(v for v, s in zip(lo, short) if s)
        flex = sum(v for v, s in zip(lo, short) if not s)
        w = [v if s else v * rest / flex for v, s in zip(lo, short)] if rest > 0 and flex > 0 else lo
    else:
        spare = line_em - sum(lo)
        lacks = [h - v for h, v in zip(hi, lo)]
        w = [v + spare * d / sum(lacks) for v, d in zip(lo, lacks)]
    total = sum(w)
    return [round(100 * x / total, 1) for x in w]


def colgroup(widths) -> str:
    return "<colgroup>" + "".join(f'<col style="width: {w}%">' for w in widths) + "</colgroup>"


def table_number(title: str) -> tuple[str | None, str]:
    """The thesis's number of a table and its title without it (``"Tab. 2 Virtual surgeries"`` ->
    ``("2", "Virtual surgeries")``); ``(None, title)`` for a table the thesis does not have (the
    template numbers those A1, A2, ... in document order)."""
    m = THESIS_TABLE.match(title)
    return (m.group(1), title[m.end():]) if m else (None, title)


def _whole(values: pd.Series) -> bool:
    """Every non-missing value is a whole number (a count read as float because a cell is blank)."""
    values = values.dropna()
    return bool(len(values)) and bool((values == values.round()).all())


# a cell text may break after an underscore or a slash (identifiers, paths), never inside a word;
# a token still longer than a column may be (MAX_WORD_EM), such as a SHA-256, is a "long-id" cell,
# which alone may break anywhere (the template's CSS)
_BREAK_AFTER = re.compile(r"([_/])")
_TD = re.compile(r"<td>([^<]*)</td>")


def _cell(m: re.Match) -> str:
    text = m.group(1)
    long_id = any(text_em(part) > MAX_WORD_EM for word in html.unescape(text).split() for part in re.split(r"(?<=[_/])", word))
    return ('<td class="long-id">' if long_id else "<td>") + _BREAK_AFTER.sub(r"\1<wbr>", text) + "</td>"


def table_html(df: pd.DataFrame, columns: list[str] | None = None, digits: int = 3, rename: Mapping | None = None,
               dtypes: Mapping | None = None) -> str:
    """A results table as HTML: floats with ``digits`` decimals, except a column of whole numbers
    that ``dtypes`` (column -> the contract's dtype, :meth:`rtsa.io.Table.dtypes_of`) declares
    INT or NUMBER (a count with a blank cell is read as float), which is printed without."""
    if columns:
        missing = [c for c in columns if c not in df.columns]
        if missing:
            raise ReportError(f"table lacks column(s) {missing}")
        df = df[columns]
    df = df.copy()
    dtypes = dict(dtypes or {})
    for c in df.columns:
        if pd.api.types.is_float_dtype(df[c]):
            places = 0 if dtypes.get(str(c)) in (INT, NUMBER) and _whole(df[c]) else digits
            df[c] = df[c].map(lambda v, d=places: fmt(v, d))
    if rename:
        df = df.rename(columns=dict(rename))
    html = df.to_html(index=False, escape=True, na_rep="–", border=0, classes="data")
    texts = df.astype(object).where(df.notna(), "–").astype(str)
    widths = column_widths(list(df.columns), [texts.iloc[:, i].tolist() for i in range(texts.shape[1])], TABLE_LINE_EM["data"])
    html = re.sub(r"(<table[^>]*>)", lambda m: m.group(1) + colgroup(widths), html, count=1)
    # long snake_case headers may break after an underscore, so wide tables fit a printed page
    html = re.sub(r"<th>([^<]*)</th>", lambda m: "<th>" + m.group(1).replace("_", "_<wbr>") + "</th>", html)
    html = _TD.sub(_cell, html)
    return f'<div class="table-wrap">{html}</div>'


def flow_block(ctx: Context, spec: Mapping) -> dict:
    """CONSORT-style counts: items in -> exclusions with reasons -> items analysed."""
    cohort = ctx.table(spec["cohort"])
    excl = ctx.table(spec["exclusions"])
    if spec.get("whole_item_column"):
        col = spec["whole_item_column"]
        excl = excl[excl[col].isna() | (excl[col].astype(str) == "")]
    id_col = spec["id"]
    excluded = excl.drop_duplicates(id_col)
    # items excluded that are not in the sheet (e.g. stray annotation folders) are not counted in
    n_analysed = int(cohort[id_col].nunique())
    n_in = n_analysed + int(len(excluded))
    rows = [{"id": r[id_col], "reason": r[spec.get("reason", "reason")]} for _, r in excluded.iterrows()]
    out = {"n_in": n_in, "n_out": n_analysed, "unit_in": spec["unit_in"], "unit_out": spec["unit_out"],
           "exclusions": rows, "colgroup": colgroup(column_widths(
               ["excluded", "reason"], [[r["id"] for r in rows], [r["reason"] for r in rows]], TABLE_LINE_EM["data"]))}
    if spec.get("count_out_column"):
        out["n_out_groups"] = int(cohort[spec["count_out_column"]].nunique())
        out["unit_out_groups"] = spec.get("unit_out_groups", spec["count_out_column"])
    return out


def absent_block(chapter: Mapping, why: str) -> dict:
    """A chapter of a stage that is not in this study: its title and why (no data configured)."""
    return {"id": chapter["id"], "title": chapter["title"], "thesis": chapter.get("thesis", ""),
            "missing": f"Not in this study: {why}.", "method": "", "parameters": [], "flows": [], "sentences": [],
            "tables": [], "figures": [], "gallery": []}


def chapter_block(ctx: Context, chapter: Mapping, figures_dir: str) -> dict:
    out = {"id": chapter["id"], "title": chapter["title"], "thesis": chapter.get("thesis", ""), "missing": None,
           "method": "", "parameters": [], "flows": [], "sentences": [], "tables": [], "figures": [], "gallery": [], "gallery_caption": ""}
    required = [ctx.contract(name) for name in chapter.get("requires", [])]
    missing = [str(t) for t in required
               if not ctx.path(t).exists() or (ctx.registered is not None and str(t) not in ctx.registered)]
    if missing:
        why = render_text(chapter.get("missing", "the stage's outputs"), ctx)
        out["missing"] = f"This part was not built: {why}. Missing: " + ", ".join(missing) + "."
        for stem in chapter.get("figures", []):
            ctx.used_figures.add(stem)
        return out
    out["method"] = rst_to_html(render_text(chapter["method"], ctx)) if chapter.get("method") else ""
    params = []
    for key in chapter.get("parameters", []):
        value = cfg_value(ctx.config, key)
        params.append({"key": key, "value": value if not isinstance(value, (dict, list)) else yaml.safe_dump(value, default_flow_style=True).strip(),
                       "description": schema_description(ctx.schema_dir, key)})
    out["parameters"] = params
    out["parameters_colgroup"] = colgroup(column_widths(
        ["config key", "value", "meaning"], [[p[k] for p in params] for k in ("key", "value", "description")],
        TABLE_LINE_EM["params"], mono_em=(0.6, None, None)))  # the keys: DejaVu Sans Mono at 0.85 em, with room
    out["flows"] = [flow_block(ctx, f) for f in chapter.get("flows", [])]
    sentences = []
    for s in chapter.get("sentences", []):
        if s.get("optional") and not ctx.exists(s["file"]):  # an on-demand table not built in this run
            continue
        df = ctx.table(s["file"])
        if "name" in s:
            df = df[df["name"].isin(s["name"] if isinstance(s["name"], list) else [s["name"]])]
        sentences.extend(str(v) for v in df[s.get("column", "sentence")].dropna() if str(v).strip())
    out["sentences"] = sentences
    tables = []
    for t in chapter.get("tables", []):
        if t.get("optional") and not ctx.exists(t["file"]):
            continue
        df = ctx.table(t["file"])
        for key, want in (t.get("where") or {}).items():
            df = df[df[key].astype(str).isin([str(w) for w in (want if isinstance(want, list) else [want])])]
        number, title = table_number(render_text(t["title"], ctx))
        tables.append({"title": title, "number": number, "html": table_html(
            df, t.get("columns"), t.get("digits", 3), t.get("rename"), dtypes=ctx.contract(t["file"]).dtypes_of(df.columns))})
    out["tables"] = tables
    out["figures"] = [figure_block(ctx, stem, figures_dir) for stem in chapter.get("figures", [])]
    gallery = []
    for g in chapter.get("galleries", []):
        for p in _gallery_files(ctx, g):
            ctx.used_files.add(p.relative_to(ctx.root).as_posix())
            # the label: the file's stem (`label: stem`, a gallery folder of <id>.png files) or one
            # folder of its path (`label_part`, default the folder holding the file)
            label = p.stem if g.get("label") == "stem" else p.relative_to(ctx.root).parts[g.get("label_part", -2)]
            gallery.append({"label": label, "img": _img(ctx, p, label, "thumb")})
    out["gallery"] = gallery
    captions = [render_text(g["caption"], ctx) for g in chapter.get("galleries", []) if g.get("caption")]
    out["gallery_caption"] = " ".join(c.strip() for c in captions)
    return out


def _gallery_files(ctx: Context, spec: Mapping) -> list[Path]:
    """A gallery's PNGs, by path: the files its ``index`` table lists in the column ``images``
    (none while the table is missing), or those matching ``glob`` below the working directory."""
    if "index" not in spec:
        return sorted(ctx.root.glob(spec["glob"]))
    if not ctx.exists(spec["index"]):
        return []
    files = ctx.table(spec["index"])[spec.get("images", "file")].dropna().astype(str)
    return sorted(ctx.path(f) for f in files if f.lower().endswith(".png") and ctx.path(f).is_file())


def build_html(spec: Mapping, config: Mapping, *, workers: int = 1, **kw) -> str:
    """The document (:func:`build_page`) with its figures embedded; the embedded copies are made
    in ``workers`` processes."""
    copies = ImageCopies(workers)
    try:
        page, _ = build_page(spec, config, copies=copies, **kw)
        return render(page, copies)
    finally:
        copies.close()


def build_page(spec: Mapping, config: Mapping, *, root: str | Path, report_dir: str | Path,
               schema_dir: str | Path, provenance, figures_dir: str = figure_registry.FIGURES,
               expected_figures=None, registered=None, chapter_figures=None,
               copies: ImageCopies | None = None, tables: Mapping | None = None,
               absent: Mapping | None = None, demo_notices: Mapping | None = None) -> tuple[str, list]:
    """The document, its images as placeholders, and the images' (PNG, width) list
    (:func:`render` fills them in). A chapter's figures are
    ``chapter_figures[chapter id]`` (the figure registry's stems of that stage), else the
    chapter's own ``figures`` list of the spec. ``provenance``: a mapping, or a function that
    returns it (called once the chapters are built, so its work overlaps the image copies');
    ``copies``: an empty :class:`ImageCopies`, fed the page's images as they are met; ``tables``:
    the table names of the spec (name -> :class:`rtsa.io.Table`, default every stage's,
    :func:`rtsa.report.tables.contracts`); ``absent``: chapter id -> why the stage is not in this
    study (rtsa.source.absent_stages), stated in place of the chapter; ``demo_notices``: chapter id
    -> the notice that it ran on the demo beside the study's own data (rtsa.source.demo_notices)."""
    if copies is not None and copies.items:
        raise ValueError("build_page: the ImageCopies given already hold images")
    ctx = Context(config=config, root=Path(root), report_dir=Path(report_dir), schema_dir=Path(schema_dir),
                  copies=copies, tables=tables,
                  expected_figures=None if expected_figures is None else set(expected_figures),
                  registered=None if registered is None else {Path(r).as_posix() for r in registered})
    chapter_figures = dict(chapter_figures or {})
    # a chapter with `when: <config key>` is in the document only while that setting is true
    absent, notices = dict(absent or {}), dict(demo_notices or {})
    # what the numbers were computed from: the demo (said so) or the study's sheets (with checksums)
    data = datasource.statements(config, root)
    chapters = [absent_block(ch, absent[ch["id"]]) if ch["id"] in absent else
                {**chapter_block(ctx, {**ch, "figures": chapter_figures.get(ch["id"], ch.get("figures", []))},
                                 figures_dir), "demo_notice": notices.get(ch["id"], ""),
                 "data_source": data["chapters"].get(ch["id"], "")}
                for ch in spec["chapters"] if not ch.get("when") or cfg_value(config, ch["when"])]
    # every figure the workflow made appears: those no chapter lists go to a last chapter
    made = sorted({p.stem for p in ctx.path(figures_dir).glob("*.png")}) if ctx.path(figures_dir).is_dir() else []
    extra = [s for s in made if s not in ctx.used_figures]
    if extra:
        chapters.append({"id": "further-figures", "title": "Further figures", "thesis": "", "missing": None,
                         "method": "", "parameters": [], "flows": [], "sentences": [], "tables": [],
                         "figures": [figure_block(ctx, s, figures_dir) for s in extra], "gallery": []})
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(TEMPLATES), autoescape=jinja2.select_autoescape(["html"]),
                             undefined=jinja2.StrictUndefined)
    page = env.get_template("dissertation.html.j2").render(
        title=render_text(spec["title"], ctx), chapters=chapters, data_sources=data["title"],
        provenance=provenance() if callable(provenance) else provenance,
    )
    if re.search(r"\{\{|\{%", page):
        raise ReportError("an unfilled placeholder remains in the document")
    return page, ctx.embeds


def write_pdf(html_text: str, path: str | Path, images=None) -> str:
    """Render the HTML to PDF with WeasyPrint; raise ReportError naming what is missing.
    ``images``: a function giving the PNG bytes of the page's image ``i`` (``src="rtsa-embed:i"``,
    :meth:`ImageCopies.pdf_png`); WeasyPrint asks for each image as it builds the page."""
    try:
        import weasyprint
    except (ImportError, OSError) as exc:  # OSError: pango/cairo system libraries missing
        raise ReportError(
            "the PDF needs WeasyPrint and its system libraries (pango); install them "
            f"(Debian: apt install libpango-1.0-0 libpangoft2-1.0-0) or set report.pdf: false ({exc})"
        ) from exc
    from rtsa.io import atomic_path

    # fontTools subsetting of the five DejaVu faces was about 3 s of the PDF; without
    # HarfBuzz-subset (the fast one WeasyPrint uses when the system has it) the whole fonts are
    # embedded instead (about 1.5 MB more)
    from weasyprint.text.ffi import harfbuzz_subset

    class Fetcher(weasyprint.URLFetcher):
        def fetch(self, url, headers=None):
            m = re.fullmatch(r"rtsa-embed:(\d+)", url)
            if m is None:
                return super().fetch(url, headers)
            return weasyprint.urls.URLFetcherResponse(url, images(int(m.group(1))), {"Content-Type": "image/png"})

    # an image that cannot be made stops the PDF (rather than a warning and a hole in the page)
    fetcher = Fetcher(fail_on_errors=True) if images is not None else None
    try:
        with atomic_path(path) as tmp:
            weasyprint.HTML(string=html_text, url_fetcher=fetcher).write_pdf(str(tmp), full_fonts=harfbuzz_subset is None)
    except weasyprint.urls.FatalURLFetchingError as exc:  # an image copy that failed: its own error
        if isinstance(exc.__cause__, ReportError):
            raise exc.__cause__ from None
        raise
    return str(path)
