"""The figure style's process-wide cache of PDF font subsets gives the same files as without it."""

from __future__ import annotations


def _draw(style, path, title):
    fig, ax = style.new_figure()
    ax.plot([0, 1], [0, -1])
    ax.set_title(title)
    return style.save(fig, path)


def test_font_subsets_kept_per_process_give_the_same_pdf(tmp_path):
    from matplotlib.backends import _backend_pdf_ps as pdf_ps

    from rtsa.figures import style

    memo = pdf_ps.get_glyphs_subset
    assert getattr(memo, "rtsa_memoised", False)
    style._SUBSETS.clear()
    first = _draw(style, tmp_path / "a", "G01 (left, concentric): COR 3.2 mm")  # subsets made by fontTools
    n = len(style._SUBSETS)
    assert n >= 1
    again = _draw(style, tmp_path / "b", "G01 (left, concentric): COR 3.2 mm")  # the same subsets, from the cache
    assert len(style._SUBSETS) == n
    other = _draw(style, tmp_path / "c", "G02 (right, eccentric): COR 4.7 mm")  # other glyphs: a new subset
    assert len(style._SUBSETS) > n
    pdf_ps.get_glyphs_subset = memo.original  # without the cache
    try:
        fresh = _draw(style, tmp_path / "d", "G01 (left, concentric): COR 3.2 mm")
        fresh_other = _draw(style, tmp_path / "e", "G02 (right, eccentric): COR 4.7 mm")
    finally:
        pdf_ps.get_glyphs_subset = memo
    pdfs = [files[0] for files in (first, again, fresh)]
    assert all(p.suffix == ".pdf" for p in pdfs) and b"FontFile2" in pdfs[0].read_bytes()
    assert pdfs[0].read_bytes() == pdfs[1].read_bytes() == pdfs[2].read_bytes()
    assert other[0].read_bytes() == fresh_other[0].read_bytes()
    assert other[0].read_bytes() != pdfs[0].read_bytes()
