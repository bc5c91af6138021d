"""The figure style's save path: one layout for every format, opaque PNGs as RGB, shared x labels."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from PIL import Image  # noqa: E402

from rtsa.figures import msk as msk_figs  # noqa: E402
from rtsa.figures.style import DEFAULT_STYLE, new_figure, save  # noqa: E402

STYLE = {**DEFAULT_STYLE, "dpi": 100}


def _grid(style, title="Fig"):
    """A dense grid of shared-x panels with titles, labels, an offset text and a colorbar."""
    fig, axes = new_figure(style, 3, 4, aspect=0.8, sharex=True)
    x = np.linspace(0, 150, 60)
    for i, ax in enumerate(axes.ravel()):
        ax.plot(x, np.sin(x / (10 + i)) * 10 ** (i - 4), label=f"line {i}")
        ax.set_title(f"panel {i} [N]", fontsize="x-small")
    im = axes[0, 0].imshow(np.arange(12.0).reshape(3, 4), extent=(0, 150, 0, 1e-4), aspect="auto")
    fig.colorbar(im, ax=axes[0, 0]).set_label("value [-]")
    axes[0, 0].legend(loc="best", fontsize="xx-small")
    fig.suptitle(title)
    return fig


def _pixels(path):
    return np.asarray(Image.open(path).convert("RGB"))


@pytest.mark.parametrize("preset", ["single_column", "double_column"])
def test_one_layout_gives_the_png_of_a_plain_tight_savefig(tmp_path, preset):
    """save() lays the figure out once and hands the box to every format; its PNG is the PNG that
    savefig with constrained layout and bbox_inches='tight' writes for the same figure."""
    style = {**STYLE, "preset": preset}
    reference = _grid(style)
    reference.savefig(tmp_path / "plain.png", dpi=style["dpi"], bbox_inches="tight", metadata={"Software": "rtsa"})
    plt.close(reference)
    written = save(_grid(style), tmp_path / "fig", style)
    assert [p.name for p in written] == ["fig.pdf", "fig.png"]
    assert np.array_equal(_pixels(tmp_path / "plain.png"), _pixels(tmp_path / "fig.png"))


def test_save_leaves_no_layout_engine_and_the_same_box_for_each_format(tmp_path, monkeypatch):
    boxes = []
    real = matplotlib.figure.Figure.savefig

    def spy(self, *args, **kwargs):
        assert self.get_layout_engine() is None  # savefig neither lays out nor draws to measure
        boxes.append(kwargs["bbox_inches"])
        return real(self, *args, **kwargs)

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", spy)
    save(_grid(STYLE), tmp_path / "fig", {**STYLE, "formats": ["pdf", "png", "svg"]})
    assert len(boxes) == 3 and all(b is boxes[0] for b in boxes)
    w, h = Image.open(tmp_path / "fig.png").size
    assert (w, h) == pytest.approx((boxes[0].width * STYLE["dpi"], boxes[0].height * STYLE["dpi"]), abs=1)


def test_an_empty_figure_is_saved(tmp_path):
    written = save(plt.figure(), tmp_path / "empty", STYLE)
    assert all(p.stat().st_size > 0 for p in written)


@pytest.mark.parametrize("preset", ["single_column", "double_column"])
def test_shared_x_label_fits_the_figure_width(preset):
    style = {**STYLE, "preset": preset}
    fig, axes = new_figure(style, 2, 2, sharex=True)
    msk_figs.shared_xlabel(fig, msk_figs.X_LABEL["arm_elevation"])
    fig.draw_without_rendering()
    label = fig._supxlabel
    assert label.get_fontsize() == pytest.approx(matplotlib.rcParams["axes.labelsize"])
    assert label.get_window_extent().width <= fig.bbox.width
    assert label.get_text().replace("\n", " ") == msk_figs.X_LABEL["arm_elevation"]
    plt.close(fig)


def test_png_is_rgb_when_opaque_with_the_pixels_dpi_and_software_of_matplotlibs_png(tmp_path):
    fig = _grid(STYLE)
    fig.savefig(tmp_path / "plain.png", dpi=STYLE["dpi"], bbox_inches="tight", metadata={"Software": "rtsa"})
    plt.close(fig)
    save(_grid(STYLE), tmp_path / "fig", {**STYLE, "formats": ["png"]})
    ours, theirs = Image.open(tmp_path / "fig.png"), Image.open(tmp_path / "plain.png")
    assert (ours.mode, theirs.mode) == ("RGB", "RGBA")
    assert ours.info["Software"] == "rtsa" and ours.info["dpi"] == pytest.approx(theirs.info["dpi"])
    assert np.array_equal(np.asarray(ours), np.asarray(theirs)[..., :3])


def test_png_keeps_its_alpha_channel_when_something_is_transparent(tmp_path):
    fig, ax = new_figure(STYLE)
    fig.patch.set_alpha(0.0)
    ax.plot([0, 1], [0, 1])
    save(fig, tmp_path / "fig", {**STYLE, "formats": ["png"]})
    image = Image.open(tmp_path / "fig.png")
    assert image.mode == "RGBA" and np.asarray(image)[..., 3].min() == 0


def test_png_of_an_unexpected_canvas_size_is_matplotlibs_own(tmp_path, monkeypatch):
    """Should the canvas not be int(width) x int(height) of the box, matplotlib writes the PNG."""
    import rtsa.figures.style as style

    real = matplotlib.figure.Figure.savefig

    def short_canvas(self, fname, *args, **kwargs):
        real(self, fname, *args, **kwargs)
        if kwargs.get("format") == "rgba":
            fname.truncate(fname.tell() - 4)  # one pixel short

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", short_canvas)
    fig, ax = new_figure(STYLE)
    ax.plot([0, 1], [0, 1])
    style.save(fig, tmp_path / "fig", {**STYLE, "formats": ["png"]})
    image = Image.open(tmp_path / "fig.png")
    assert image.mode == "RGBA" and image.info["Software"] == "rtsa"


def _complex(converged: bool) -> dict:
    ring = [[np.cos(a) * 20, np.sin(a) * 20] for a in np.linspace(0, 2 * np.pi, 12)]
    outlines = {k: ring for k in ("preop_clavicle", "postop_clavicle", "preop_humerus", "preop_model",
                                  "postop_humerus", "postop_model")}
    points = {"cor_preop": [0.0, 0.0], "cor_postop": [-20.0, -5.0], "head_centre_postop": [-15.0, -20.0]}
    res = {"cor_medial_mm": 20.0, "cor_inferior_mm": 5.0, "prolongation_axial_mm": 15.0, "prolongation_lateral_mm": 2.0}
    return {"shoulder_id": "S1", "side": "R", "glenosphere": "36", "outlines_mm": outlines, "points_mm": points,
            "results": res, "converged": converged,
            "not_converged": [] if converged else ["postop IoU"],
            "not_converged_detail": [] if converged else ["postoperative IoU 0.70 below 0.85"]}


def test_the_gallery_marks_a_shoulder_the_cohort_excludes(tmp_path, monkeypatch):
    from rtsa.figures import geometry as geo_figs

    titles = {}
    monkeypatch.setattr(geo_figs, "save", lambda fig, stem, style: titles.setdefault(stem, fig.axes[0].get_title()))
    geo_figs.shoulder_complex(_complex(True), "ok", None)
    geo_figs.shoulder_complex(_complex(False), "bad", None)
    assert titles["ok"].startswith("S1 (R, 36): COR 20.0 mm medial")
    assert titles["bad"].startswith("EXCLUDED, fit did not converge (postoperative IoU 0.70 below 0.85) - not a result")
