"""The automatic edge reader on films whose edges another model draws than the demo's renderer
(rtsa.demo.xray / shoulder_film): a second, simpler renderer here, with its own object profiles,
blur kernels, noise and display (the reader's edge model must not be derived from the
demo's physics).

The renderer draws the humeral body as a band of the true width between two straight edges,
each pixel the exact area mean of the object's profile (4 x 4 samples), with a stem below it and
a wider, fainter band around it (bone), on a sloping background:

* profiles: ``cylinder`` (the body's projected path, shown linearly: no log, no saturation),
  ``saturated`` (the path through 1 - exp(-4 path): a display that saturates), ``slab`` (a flat
  metal bar: a step);
* blur: ``box`` (3 x 3 uniform, the pixel aperture of a coarser detector), ``disk`` (radius 2 px,
  a defocused focal spot), ``gauss`` (SD 1.2 px);
* noise: additive Gaussian, SNR 40 (of the body's step) or 15;
* then clipped at the 97th percentile (a window that clips the metal) or not.

The reader must read every film, within 0.3 percentage points of M, with a mean absolute error of
at most 0.15. The reader's model is a cylinder's edge (path growing as sqrt(u)) through a
saturating display, blurred by a Gaussian: it knows the implant's shape, not the renderer.
Measured (this test's grid, the numbers the test prints with ``-s``): see docs/magnification.md,
"Validation against a second renderer"."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy import ndimage

from conftest import project_config
from rtsa.magnification.autoread import AutoreadSettings, read_edges

SPACING = 0.136
PROFILES = ("cylinder", "saturated", "slab")
BLURS = ("box", "disk", "gauss")


def simple_film(rng, profile: str, blur: str, m_pct: float, angle_rad: float, *, snr: float = 40.0,
                clip: bool = False, rows: int = 700, cols: int = 600, height_mm: float = 34.0):
    """A body of width (1 + M) 36.6 mm (module doc); returns the image and the true width [px]."""
    width = (1 + m_pct / 100) * 36.6 / SPACING
    r = width / 2
    h = (1 + m_pct / 100) * height_mm / SPACING
    cx, cy = cols / 2 + rng.uniform(-20, 20), rows / 2 + rng.uniform(-20, 20)
    ax = np.array([np.sin(angle_rad), np.cos(angle_rad)])
    nr = np.array([np.cos(angle_rad), -np.sin(angle_rad)])
    off = (np.arange(4) + 0.5) / 4 - 0.5
    y, x = np.mgrid[0:rows, 0:cols].astype(np.float64)
    body = np.zeros((rows, cols))
    for oy, ox in itertools.product(off, off):
        dx, dy = x + ox - cx, y + oy - cy
        t, w = dx * ax[0] + dy * ax[1], dx * nr[0] + dy * nr[1]
        inside = (np.abs(w) < r) & (np.abs(t) < h / 2)
        path = np.sqrt(np.clip(1 - (w / r) ** 2, 0, 1))
        f = {"cylinder": path, "saturated": (1 - np.exp(-4 * path)) / (1 - np.exp(-4)), "slab": np.ones_like(path)}[profile]
        stem = (np.abs(w) < 0.3 * r) & (t > h / 2) & (t < h / 2 + 600)
        body += inside * f + 0.8 * stem
    body /= len(off) ** 2
    dx, dy = x - cx, y - cy
    bone = np.abs(dx * nr[0] + dy * nr[1]) < r + 5 / SPACING
    img = 1000 + 300 * (x / cols) + 150 * np.sin(y / rows * 3) + 150 * bone + 1500 * body
    if blur == "box":
        img = ndimage.uniform_filter(img, 3)
    elif blur == "disk":
        k = (np.hypot(*np.mgrid[-2:3, -2:3]) <= 2.0).astype(float)
        img = ndimage.convolve(img, k / k.sum())
    else:
        img = ndimage.gaussian_filter(img, 1.2)
    img = img + rng.normal(0, 1500 / snr, img.shape)
    if clip:
        img = np.minimum(img, np.percentile(img, 97))
    return img.astype(np.float32), width


CASES = [(p, b, m, snr, clip) for p, b in itertools.product(PROFILES, BLURS) for m, snr, clip in
         ((6.0, 40.0, False), (14.0, 15.0, False), (20.0, 40.0, True))]


@pytest.fixture(scope="module")
def readings():
    s = AutoreadSettings.from_config(project_config()["magnification"])
    out = []
    for k, (profile, blur, m, snr, clip) in enumerate(CASES):
        rng = np.random.default_rng([27, k])
        img, width = simple_film(rng, profile, blur, m, np.radians(rng.uniform(-20, 20)), snr=snr, clip=clip)
        res = read_edges(img, SPACING, s)
        err = (res.diameter_px / width - 1) * (100 + m) if res.status == "read" else np.nan
        out.append((profile, blur, m, snr, clip, res.status, err, res.reason))
    for row in out:
        print(*row[:5], row[5], f"{row[6]:+.3f} pp", row[7])
    return out


def test_every_film_of_the_second_renderer_is_read(readings):
    refused = [r for r in readings if r[5] != "read"]
    assert refused == []


def test_the_second_renderers_films_read_within_a_third_of_a_percentage_point(readings):
    err = np.array([r[6] for r in readings])
    assert np.nanmax(np.abs(err)) <= 0.3, [(r[:5], round(r[6], 3)) for r in readings if abs(r[6]) > 0.3]
    assert np.nanmean(np.abs(err)) <= 0.15
    # no profile or blur is biased beyond 0.15 percentage points on average
    for key in (0, 1):
        for level in {r[key] for r in readings}:
            e = [r[6] for r in readings if r[key] == level]
            assert abs(np.mean(e)) <= 0.15, (level, np.mean(e))
