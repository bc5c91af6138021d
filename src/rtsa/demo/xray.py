"""The physics of the magnification study's projection radiographs: what the beam passes through,
what reaches the detector, and what the device makes of it (docs/magnification.md, "Demo films").

**Line integrals.** A film is drawn as the line integral P = sum of mu L along the beam through
every structure, in image pixels (x = column, y = row; the beam along z). The structures are
solids whose path length has a closed form: tubes (hollow, tapered cylinders whose axis lies in
the image plane: the humeral body, stem, screws, peg, bone shafts, ribs), balls and half balls
(the glenosphere), ellipsoids (glenoid, acromion, soft tissue) and plates. :class:`Grid` adds each
on the box of pixels it covers; the implant's parts are sampled 2 x 2 per pixel (the detector
integrates over its pixels; the edges' positions are exact to a fraction of a pixel).
Attenuation (:data:`MU_PER_MM`) is per mm above water at an effective energy of about 60 keV
(mass attenuation coefficients of NIST XCOM times density, rounded): soft tissue is water,
the other materials add their excess over it.

**Detector** (:func:`expose`): a point source (the heel effect: a linear gradient of the quanta
along the anode-cathode axis), the primary exp(-P), a collimated field (outside: leakage),
focal-spot blur (Gaussian, the focal spot times the object's magnification above the detector),
motion blur (a line kernel; the unreadable films only), scatter (the primary blurred by tens of
mm, times a scatter-to-primary factor), quantum noise (Poisson; Gaussian above 30 quanta),
detector blur (correlating the noise), electronic noise.

**Processing** (:func:`process`): log, beam hardening, latitude compression (minus a fraction of
the 25 mm low-pass), edge enhancement (unsharp masking: plus a gain times the image minus its
low-pass of 1-3 mm), and a clinical window to 12 bits (percentiles of the exposed field; the
metal may be clipped at the top).

Nothing here knows the reader (rtsa.magnification.autoread): the film's edges are wherever the
solids put them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

# attenuation above water at ~60 keV [1/mm] (NIST XCOM mu/rho x density, rounded)
MU_PER_MM = {
    "water": 0.0206,       # soft tissue (its thickness is water-equivalent)
    "lung": -0.0185,       # air-filled lung (0.25 g/cm3) displacing tissue
    "cortical": 0.040,     # cortical bone (1.9 g/cm3)
    "cancellous": 0.007,   # cancellous bone and marrow
    "titanium": 0.100,     # Ti6Al4V (4.4 g/cm3): humeral body, stem, baseplate, screws
    "cocrmo": 0.880,       # CoCrMo (8.3 g/cm3): metal glenosphere
    "uhmwpe": -0.0015,     # polyethylene: the reverse liner, a polyethylene glenosphere
    "lead": 5.6,           # a lead side marker
    "dense_bone": 0.060,   # heterotopic ossification, sclerotic bone
}


@dataclass
class Grid:
    """The film's line-integral map ``P`` (rows x columns, float32) and how to add solids to it."""

    rows: int
    columns: int

    def __post_init__(self):
        self.P = np.zeros((self.rows, self.columns), np.float32)

    def box(self, x0, x1, y0, y1, supersample: int = 1):
        """Pixel slices of the box [x0, x1] x [y0, y1] (clipped to the film) and the coordinates
        of its samples: arrays (k, h, w) of x and y, k = supersample^2 sub-pixel offsets (None when
        the box lies off the film)."""
        c0, c1 = max(int(np.floor(x0)), 0), min(int(np.ceil(x1)) + 1, self.columns)
        r0, r1 = max(int(np.floor(y0)), 0), min(int(np.ceil(y1)) + 1, self.rows)
        if c1 <= c0 or r1 <= r0:
            return None
        off = (np.arange(supersample) + 0.5) / supersample - 0.5
        ox, oy = np.meshgrid(off, off)
        xs = np.arange(c0, c1, dtype=np.float32)[None, None, :] + ox.reshape(-1, 1, 1).astype(np.float32)
        ys = np.arange(r0, r1, dtype=np.float32)[None, :, None] + oy.reshape(-1, 1, 1).astype(np.float32)
        return (slice(r0, r1), slice(c0, c1)), xs, ys

    def add(self, where, values) -> None:
        """Add ``values`` (k, h, w: sub-pixel samples, averaged) at ``where`` (from :meth:`box`)."""
        sl, _, _ = where
        self.P[sl] += np.mean(values, axis=0, dtype=np.float32) if values.shape[0] > 1 else values[0]


def _soft_step(z, width=0.5):
    """0 below -width, 1 above +width, linear in between (an anti-aliased step in pixels)."""
    return np.clip(0.5 + z / (2 * width), 0.0, 1.0)


def tube_path(xs, ys, p0, direction, length, r_out, r_in=(0.0, 0.0)):
    """Path length [px] through a hollow, tapered cylinder whose axis runs in the image plane from
    ``p0`` along ``direction`` for ``length``; radii (start, end) ``r_out`` and ``r_in``."""
    d = np.asarray(direction, float) / np.hypot(*direction)
    dx, dy = xs - np.float32(p0[0]), ys - np.float32(p0[1])
    t = dx * np.float32(d[0]) + dy * np.float32(d[1])
    w2 = (dx * np.float32(-d[1]) + dy * np.float32(d[0])) ** 2
    f = np.clip(t / np.float32(length), 0.0, 1.0)
    ro = np.float32(r_out[0]) + np.float32(r_out[1] - r_out[0]) * f
    path = 2 * np.sqrt(np.maximum(ro * ro - w2, 0.0))
    if max(r_in) > 0:
        ri = np.float32(r_in[0]) + np.float32(r_in[1] - r_in[0]) * f
        path = path - 2 * np.sqrt(np.maximum(ri * ri - w2, 0.0))
    return path * _soft_step(t) * _soft_step(np.float32(length) - t)


def ball_path(xs, ys, centre, radius, face_normal=None):
    """Path length [px] through a ball; with ``face_normal`` (in the image plane) only the half on
    that side of the plane through the centre (a half ball seen side-on: a half disc)."""
    dx, dy = xs - np.float32(centre[0]), ys - np.float32(centre[1])
    path = 2 * np.sqrt(np.maximum(np.float32(radius) ** 2 - dx * dx - dy * dy, 0.0))
    if face_normal is not None:
        n = np.asarray(face_normal, float) / np.hypot(*face_normal)
        path = path * _soft_step(dx * np.float32(n[0]) + dy * np.float32(n[1]))
    return path


def ellipsoid_path(xs, ys, centre, a, b, depth, angle_rad=0.0):
    """Path length [px] through an ellipsoid with in-plane semi-axes ``a`` (along ``angle_rad``
    from the x axis) and ``b``, and ``depth`` (its full thickness along the beam at its centre)."""
    c, s = np.float32(np.cos(angle_rad)), np.float32(np.sin(angle_rad))
    dx, dy = xs - np.float32(centre[0]), ys - np.float32(centre[1])
    u, v = (dx * c + dy * s) / np.float32(a), (-dx * s + dy * c) / np.float32(b)
    return np.float32(depth) * np.sqrt(np.maximum(1.0 - u * u - v * v, 0.0))


def arc_tube_path(xs, ys, centre, radius, angles, r_out, r_in=0.0):
    """Path length [px] through a tube bent along a circular arc (``centre``, ``radius``) between
    the polar angles ``angles`` (radians, y down): a rib, a clavicle."""
    dx, dy = xs - np.float32(centre[0]), ys - np.float32(centre[1])
    w = np.sqrt(dx * dx + dy * dy) - np.float32(radius)
    phi = np.arctan2(dy, dx)
    lo, hi = angles
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    dphi = np.abs((phi - np.float32(mid) + np.pi) % (2 * np.pi) - np.pi)
    inside = _soft_step((np.float32(half) - dphi) * np.float32(radius))
    path = 2 * np.sqrt(np.maximum(np.float32(r_out) ** 2 - w * w, 0.0))
    if r_in > 0:
        path = path - 2 * np.sqrt(np.maximum(np.float32(r_in) ** 2 - w * w, 0.0))
    return path * inside


def coarse_field(rows: int, columns: int, step: int, func) -> np.ndarray:
    """A smooth field (soft tissue, lungs) evaluated every ``step`` pixels by ``func(x, y)`` (2D
    coordinate arrays) and interpolated (bilinear) to the film's pixels."""
    ny, nx = -(-rows // step), -(-columns // step)
    y = (np.arange(ny, dtype=np.float32) * step + (step - 1) / 2)[:, None]
    x = (np.arange(nx, dtype=np.float32) * step + (step - 1) / 2)[None, :]
    coarse = np.asarray(func(np.broadcast_to(x, (ny, nx)), np.broadcast_to(y, (ny, nx))), np.float32)
    return upsample(coarse, step, rows, columns)


def _upsample_axis0(coarse: np.ndarray, f: int, n: int) -> np.ndarray:
    """Linear interpolation along axis 0 of block-centred samples (block k at k f + (f - 1) / 2)
    to ``n`` samples, constant beyond the outer ones: per phase p of the f output samples of a
    block, two slices of the edge-padded grid and their weights."""
    nq = -(-n // f)
    pad = np.concatenate([coarse[:1], coarse, coarse[-1:], coarse[-1:]], axis=0)  # pad[q + 1] = coarse[q]
    need = nq + 2
    if pad.shape[0] < need:
        pad = np.concatenate([pad] + [coarse[-1:]] * (need - pad.shape[0]), axis=0)
    out = np.empty((nq, f) + coarse.shape[1:], np.float32)
    for p in range(f):
        u = 1 + (p - (f - 1) / 2) / f  # position of sample q f + p in the padded grid, minus q
        o = int(np.floor(u))
        w = np.float32(u - o)
        out[:, p] = pad[o:o + nq] * (1 - w) + pad[o + 1:o + 1 + nq] * w
    out = out.reshape((nq * f,) + coarse.shape[1:])[:n]
    # beyond the outer samples: constant (the padding gives the first and last values there)
    return out


def upsample(coarse: np.ndarray, f: int, rows: int, columns: int) -> np.ndarray:
    """Bilinear interpolation of a grid of block-centred samples (block k at pixel k f + (f - 1) / 2,
    :func:`block_mean`) to ``rows`` x ``columns`` pixels (constant beyond the outer samples)."""
    half = _upsample_axis0(np.ascontiguousarray(coarse.T, dtype=np.float32), f, columns).T
    return np.ascontiguousarray(_upsample_axis0(np.ascontiguousarray(half), f, rows))


def block_mean(img: np.ndarray, f: int) -> np.ndarray:
    """Means of f x f blocks (the last partial blocks padded by the edge values)."""
    r, c = -(-img.shape[0] // f) * f, -(-img.shape[1] // f) * f
    pad = img if (r, c) == img.shape else np.pad(img, ((0, r - img.shape[0]), (0, c - img.shape[1])), mode="edge")
    return pad.reshape(r // f, f, c // f, f).mean(axis=(1, 3), dtype=np.float32)


def low_pass(img: np.ndarray, sigma_px: float) -> np.ndarray:
    """Gaussian low-pass of SD ``sigma_px``; above 6 px on a grid reduced by 4 (by 16 above 40 px:
    the result is smooth on that scale)."""
    if sigma_px <= 6:
        return ndimage.gaussian_filter(img, sigma_px, mode="nearest")
    f = 4 if sigma_px < 40 else 16
    return upsample(ndimage.gaussian_filter(block_mean(img, f), sigma_px / f, mode="nearest"), f, *img.shape)


@dataclass(frozen=True)
class Exposure:
    """How one film is exposed and read out (module doc); ``field``: the exposed field as a
    (rows x columns) float32 map in [0, 1] (None = the whole detector)."""

    quanta: float            # quanta per pixel of the unattenuated beam at the film's centre
    heel: float              # relative change of the quanta from the film's top to its bottom
    focal_blur_px: float     # SD of the focal spot's blur at the detector [px]
    detector_blur_px: float  # SD of the detector's blur [px]
    scatter_fraction: float  # scatter: this times the primary blurred by scatter_sigma_px
    scatter_sigma_px: float
    electronic_noise: float  # SD of the electronic noise [quanta]
    motion_px: float = 0.0   # length of a motion blur [px] (0: none)
    motion_angle_rad: float = 0.0


def _motion_blur(img: np.ndarray, length_px: float, angle_rad: float) -> np.ndarray:
    """The mean of ``img`` shifted by whole pixels along a line of ``length_px`` at ``angle_rad``."""
    n = max(int(np.ceil(length_px)), 2)
    out = np.zeros_like(img)
    pad = n + 1
    big = np.pad(img, pad, mode="edge")
    for t in np.linspace(-length_px / 2, length_px / 2, n):
        dx, dy = int(round(t * np.cos(angle_rad))), int(round(t * np.sin(angle_rad)))
        out += big[pad + dy:pad + dy + img.shape[0], pad + dx:pad + dx + img.shape[1]]
    return out / np.float32(n)


def expose(P: np.ndarray, e: Exposure, field, rng: np.random.Generator) -> np.ndarray:
    """Detected quanta per pixel of the line-integral map ``P`` (module doc). Draws from ``rng``:
    the noise (quantum and electronic in one normal draw, the electronic variance added to the
    quantum one; Poisson where fewer than 30 quanta are expected in the exposed field)."""
    rows = P.shape[0]
    heel = (np.float32(e.quanta) * (1.0 + e.heel * (np.arange(rows, dtype=np.float32) / rows - 0.5)))[:, None]
    primary = np.exp(-P)
    primary *= heel
    if field is not None:
        primary *= field
    primary = ndimage.gaussian_filter(primary, e.focal_blur_px, mode="nearest", truncate=3.0)
    if e.motion_px > 1:
        # a uniform motion during the exposure: the primary averaged along a line
        primary = upsample(_motion_blur(block_mean(primary, 2), e.motion_px / 2, e.motion_angle_rad), 2, *P.shape)
    mean = low_pass(primary, e.scatter_sigma_px)
    mean *= np.float32(e.scatter_fraction)
    mean += primary
    z = rng.standard_normal(mean.shape, dtype=np.float32)
    noisy = np.sqrt(mean + np.float32(e.electronic_noise) ** 2)
    noisy *= z
    noisy += mean
    low = mean < 30
    if field is not None:
        low &= field > 0.02
    if low.any():
        noisy[low] = rng.poisson(mean[low]).astype(np.float32)
    return ndimage.gaussian_filter(noisy, e.detector_blur_px, mode="nearest", truncate=3.0)


@dataclass(frozen=True)
class Processing:
    """The device's image processing of one film (module doc)."""

    hardening: float          # beam hardening: log value v -> v / (1 + hardening v)
    latitude: float           # fraction of the 25 mm low-pass subtracted (dynamic range compression)
    enhancement_gain: float   # unsharp-mask gain (0: none)
    enhancement_sigma_px: float
    window_low_pct: float     # percentiles of the exposed field mapped to 0 and 4095
    window_high_pct: float
    window_high_cap: float | None = None  # a window top below the percentile (the dense-bone film)


def process(quanta: np.ndarray, reference: float, p: Processing, spacing_mm: float, field) -> np.ndarray:
    """12-bit stored values (MONOCHROME2: bright = dense) of the detected ``quanta``; ``reference``:
    the unattenuated quanta (the log's zero); ``field``: the exposed field (the window's statistics
    come from it)."""
    v = np.log(np.float32(reference) / np.maximum(quanta, 0.5))
    v = v / (1 + np.float32(p.hardening) * np.maximum(v, 0))
    lat_sigma = 25.0 / spacing_mm
    base = low_pass(v, lat_sigma)
    v = v - np.float32(p.latitude) * (base - np.float32(np.median(base)))
    if p.enhancement_gain > 0:
        v = v + np.float32(p.enhancement_gain) * (v - low_pass(v, p.enhancement_sigma_px))
    sample = v[::4, ::4] if field is None else v[::4, ::4][field[::4, ::4] > 0.99]
    lo, hi = np.percentile(sample, [p.window_low_pct, p.window_high_pct])
    if p.window_high_cap is not None:
        hi = min(hi, p.window_high_cap)
    return np.clip(np.round((v - lo) / (hi - lo) * 4095.0), 0, 4095).astype(np.uint16)


def log_value(quanta_ratio: float, hardening: float) -> float:
    """The processed log value (before latitude compression) of a transmission ``quanta_ratio``."""
    v = -np.log(quanta_ratio)
    return v / (1 + hardening * max(v, 0))


def lead_letter(xs, ys, origin, size, letter):
    """1 inside a blocky letter L or R of height ``size`` px with its top-left corner at ``origin``."""
    u, v = (xs - origin[0]) / size, (ys - origin[1]) / size
    bar = lambda x0, x1, y0, y1: (u >= x0) & (u <= x1) & (v >= y0) & (v <= y1)  # noqa: E731
    m = bar(0.0, 0.16, 0.0, 1.0)
    if letter == "L":
        m |= bar(0.0, 0.62, 0.84, 1.0)
    else:
        m |= bar(0.0, 0.6, 0.0, 0.16) | bar(0.46, 0.62, 0.0, 0.5) | bar(0.0, 0.6, 0.42, 0.56)
        m |= (np.abs(u - 0.2 - (v - 0.5) * 0.8) < 0.09) & (v >= 0.5) & (v <= 1.0)
    return m.astype(np.float32)
