"""One figure style for the whole dissertation.

Every figure function takes tables (never raw data), builds a matplotlib figure with
:func:`new_figure` and writes it with :func:`save`, which writes each configured format
(vector PDF and PNG by default) next to each other. The style is driven by the ``figures``
block of the config (widths for a journal's single and double column, font size, dpi).
"""

from __future__ import annotations

import io
from collections.abc import Mapping
from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from PIL import Image  # noqa: E402
from PIL.PngImagePlugin import PngInfo  # noqa: E402
from rtsa.io import atomic_path  # noqa: E402

MM_PER_INCH = 25.4

# The style for library use with a partial or no style (tests, notebooks); the workflow always
# passes config/config.yaml's `figures` section, and a test keeps these values equal to it.
DEFAULT_STYLE = {
    "preset": "double_column",
    "presets": {
        "single_column": {"width_mm": 85.0, "font_size_pt": 7.0},
        "double_column": {"width_mm": 170.0, "font_size_pt": 8.0},
    },
    "aspect": 0.62,
    "dpi": 300,
    "formats": ["pdf", "png"],
    "palette": ["#1f4e79", "#c0504d", "#4f8a3c", "#e69f00", "#7f5fa8", "#56b4e9", "#6b6b6b", "#d55e00"],
}

# Consistent colours for recurring groups across chapters.
GROUP_COLOURS = {"all": "#4d4d4d", "F": "#c0504d", "M": "#1f4e79"}


def _merged(style: Mapping | None) -> dict:
    out = {k: (dict(v) if isinstance(v, dict) else v) for k, v in DEFAULT_STYLE.items()}
    for key, value in (style or {}).items():
        if key == "presets" and isinstance(value, Mapping):
            out["presets"] = {**out["presets"], **{k: dict(v) for k, v in value.items()}}
        else:
            out[key] = value
    return out


def apply_style(style: Mapping | None = None) -> dict:
    """Set matplotlib's rcParams from the config's ``figures`` block; return the merged style."""
    s = _merged(style)
    preset = s["presets"][s["preset"]]
    fs = float(preset["font_size_pt"])
    plt.rcParams.update(
        {
            "font.family": "DejaVu Sans",
            "font.size": fs,
            "axes.titlesize": fs + 1,
            "axes.labelsize": fs,
            "xtick.labelsize": fs - 1,
            "ytick.labelsize": fs - 1,
            "legend.fontsize": fs - 1,
            "legend.frameon": False,
            "axes.spines.top": False,
            "axes.spines.right": False,
            "axes.linewidth": 0.6,
            "lines.linewidth": 1.2,
            "xtick.major.width": 0.6,
            "ytick.major.width": 0.6,
            "axes.prop_cycle": matplotlib.cycler(color=list(s["palette"])),
            "savefig.bbox": "tight",
            "savefig.pad_inches": 0.02,
            "pdf.fonttype": 42,  # TrueType in PDFs: editable text for journals
            "svg.fonttype": "none",
        }
    )
    return s


def new_figure(style: Mapping | None = None, nrows: int = 1, ncols: int = 1, *,
               width: str | None = None, aspect: float | None = None, **kwargs):
    """A figure of the configured width (``width``: 'single_column'/'double_column' override)."""
    s = apply_style(style)
    preset = s["presets"][width or s["preset"]]
    w_in = float(preset["width_mm"]) / MM_PER_INCH
    h_in = w_in * float(aspect if aspect is not None else s["aspect"])
    fig, axes = plt.subplots(nrows, ncols, figsize=(w_in, h_in), constrained_layout=True, **kwargs)
    return fig, axes


def legend_below(fig, axes, ncol: int | None = None) -> None:
    """One legend for the figure below its panels (off the data): each label once, in the order
    the panels first show it; ``ncol`` columns (default: one row)."""
    handles, labels = [], []
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    fig.legend(handles, labels, loc="outside lower center", ncol=ncol or max(len(labels), 1), fontsize="x-small",
               frameon=False)


def save(fig, stem: str | Path, style: Mapping | None = None) -> list[Path]:
    """Write ``stem.<fmt>`` for each configured format; return the paths written."""
    s = _merged(style)
    stem = Path(stem)
    if stem.suffix in {".pdf", ".png", ".svg"}:
        stem = stem.with_suffix("")
    stem.parent.mkdir(parents=True, exist_ok=True)
    dpi = int(s["dpi"])
    bbox = fixed_layout(fig, dpi)
    written = []
    for fmt in s["formats"]:
        out = stem.with_suffix(f".{fmt}")
        with atomic_path(out) as tmp:
            if fmt == "png":
                write_png(fig, tmp, dpi, bbox)
            else:
                fig.savefig(tmp, format=fmt, dpi=dpi, bbox_inches=bbox, metadata=_metadata(fmt))
        written.append(out)
    plt.close(fig)
    return written


def fixed_layout(fig, dpi: int):
    """Lay ``fig`` out once for all its formats; return the box to save (inches).

    ``savefig`` with a layout engine (constrained layout) and ``bbox_inches="tight"`` draws the
    figure twice per file - once without output, to lay it out and measure the tight box, and
    once to write it - so two formats cost four draws and two layouts, most of a figure's time
    in the dense grids. Here the layout is made once, at the raster dpi (the positions the PNG
    had), the axes stay where it put them (no layout engine) and the tight box, padded by
    ``savefig.pad_inches``, is handed to every ``savefig``: one draw per file.
    """
    fig.set_dpi(dpi)
    fig.draw_without_rendering()  # runs the layout engine
    bbox = fig.get_tightbbox(fig.canvas.get_renderer())
    pad = plt.rcParams["savefig.pad_inches"]
    with plt.rc_context({"figure.autolayout": False, "figure.constrained_layout.use": False}):
        fig.set_layout_engine(None)  # no engine at all ('none' keeps a placeholder that savefig draws for)
    return bbox.padded(pad)


def write_png(fig, path, dpi: int, bbox) -> None:
    """The PNG of ``fig`` (laid out by :func:`fixed_layout`, ``bbox`` its box), as RGB when every
    pixel is opaque.

    matplotlib writes the Agg canvas as RGBA; a figure on its opaque background has alpha 255
    everywhere, and the fourth channel only costs: the same pixels as RGB take about half the
    time to compress (zlib at PIL's default level) and make a file about a tenth smaller. The
    canvas is drawn by ``savefig`` (format ``rgba``: the same draw and box as for ``png``; the
    canvas is int(width) x int(height) of the box at the dpi, as matplotlib's Agg renderer makes
    it), the file written by PIL with what matplotlib's PNG has: the dpi and the ``Software``
    text. A canvas with a transparent pixel is written as RGBA, and one of another size by
    matplotlib's own PNG writer.
    """
    buf = io.BytesIO()
    fig.savefig(buf, format="rgba", dpi=dpi, bbox_inches=bbox)
    width, height = int(bbox.width * dpi), int(bbox.height * dpi)
    raw = np.frombuffer(buf.getbuffer(), np.uint8)
    if raw.size != 4 * width * height:
        fig.savefig(path, format="png", dpi=dpi, bbox_inches=bbox, metadata=_metadata("png"))
        return
    rgba = raw.reshape(height, width, 4)
    opaque = bool((rgba[..., 3] == 255).all())
    image = Image.fromarray(np.ascontiguousarray(rgba[..., :3]) if opaque else rgba, "RGB" if opaque else "RGBA")
    info = PngInfo()
    for key, value in _metadata("png").items():
        info.add_text(key, value)
    image.save(path, format="png", pnginfo=info, dpi=(dpi, dpi))


def _metadata(fmt: str) -> dict | None:
    # Fixed metadata so that re-running a figure gives the same bytes where the backend allows.
    if fmt == "pdf":
        return {"Creator": "rtsa", "Producer": "matplotlib", "CreationDate": None}
    if fmt == "svg":
        return {"Date": None}
    if fmt == "png":
        return {"Software": "rtsa"}
    return None
