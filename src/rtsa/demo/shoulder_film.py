"""The magnification study's films: a whole AP shoulder radiograph after reverse arthroplasty at the
device's size, with its imaging conditions (docs/magnification.md, "Demo films").

A film (:func:`render_film`) shows, at the true magnification of the humeral body: the soft tissue
of the arm, shoulder and trunk (its thickness grows with the BMI) and the lungs, the humerus
(cortex and cancellous bone, the metaphysis flaring around the implant), the scapula (glenoid,
neck, lateral border, body, acromion, coracoid), the clavicle, the ribs, a lead side marker, and
the implant (:mod:`rtsa.demo.reverse_implant`); exposed, read out and processed by
:mod:`rtsa.demo.xray`. The patient's side puts the humerus on the image's left (right shoulder)
or right.

Conditions (:class:`FilmConditions`, assigned in equal shares by :func:`assign_conditions`; config
``demo.magnification.films``): photometric interpretation, dose, bone overlap (``none``: the
humeral cortex only; ``scapula``: the lateral border crosses the body's medial edge; ``heavy``: the
scapular neck lies over both edges), edge enhancement, field of view (``full`` detector,
``collimated`` to a field around the shoulder, ``cropped``: a collimated film written as its
field only), the file's encoding; the in-plane tilt is the axis angle drawn with the cohort.
Three kinds of films are unreadable on purpose: ``off_film`` (the film's top edge cuts the body
a few mm above its distal end), ``motion_blur`` (the patient moved by 8-14 mm across the body
during the exposure), ``dense_bone`` (a dense ossification lies over the whole body, clipped by
the window).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from rtsa.demo import xray
from rtsa.demo.implant import HUMERAL_BODY_DIAMETER_MM
from rtsa.demo.reverse_implant import draw_implant

UNREADABLE = ("off_film", "motion_blur", "dense_bone")
OFF_FILM_MAX_TILT_DEG = 5.0  # the off-film film's body is near vertical: the film's top edge cuts both edges alike


@dataclass(frozen=True)
class FilmConditions:
    """How one film is taken, processed and written (module doc)."""

    photometric: str = "MONOCHROME2"
    dose: float = 400.0          # quanta per pixel behind the arm's soft tissue at the body
    overlap: str = "none"        # none | scapula | heavy
    enhancement: str = "none"    # none | moderate | strong
    field: str = "full"          # full | collimated | cropped
    encoding: str = "explicit"   # explicit | rle | jpeg_ls | jpeg_lossless
    unreadable: str = ""         # "" | off_film | motion_blur | dense_bone


def _shares(rng, n: int, levels, weights=None) -> list:
    """``n`` labels, each level as often as its weight's share (largest remainders), shuffled."""
    w = np.ones(len(levels)) if weights is None else np.asarray(weights, float)
    exact = w / w.sum() * n
    counts = np.floor(exact).astype(int)
    for k in np.argsort(-(exact - counts), kind="stable")[: n - counts.sum()]:
        counts[k] += 1
    labels = [lv for lv, c in zip(levels, counts) for _ in range(c)]
    return [labels[k] for k in rng.permutation(n)]


def assign_conditions(cfg: Mapping, rng: np.random.Generator, image_ids, included, independent, tilts_deg) -> list:
    """Every film's :class:`FilmConditions` (config ``demo.magnification.films``): each condition's
    levels in equal (or the configured) shares over the films, independently of one another; the
    unreadable films among the included films that the independent observers do not read (the
    off-film one among those within 5 deg of vertical). Draws, in this order: photometric, dose,
    overlap, enhancement, field, encoding, unreadable films."""
    n = len(image_ids)
    n_m1 = int(round(float(cfg["monochrome1_fraction"]) * n))
    photometric = _shares(rng, n, ["MONOCHROME1", "MONOCHROME2"], [n_m1, n - n_m1])
    dose = _shares(rng, n, [float(d) for d in cfg["dose_quanta"]])
    overlap = _shares(rng, n, ["none", "scapula", "heavy"])
    enhancement = _shares(rng, n, list(cfg["enhancement_gain"]))
    fields = _shares(rng, n, list(cfg["field"]), list(cfg["field"].values()))
    encodings = _shares(rng, n, list(cfg["encodings"]), list(cfg["encodings"].values()))
    pool = [i for i in range(n) if included[i] and image_ids[i] not in independent]
    pool += [i for i in range(n) if included[i] and image_ids[i] in independent]  # if too few
    unreadable = [""] * n
    for kind in UNREADABLE:
        for _ in range(int(cfg["unreadable"][kind])):
            free = [i for i in pool if not unreadable[i]]
            if not free:
                raise ValueError("demo.magnification.films.unreadable: more unreadable films than included images")
            if kind == "off_film":
                tilt = np.abs(np.asarray([tilts_deg[i] for i in free]))
                near = [i for i, t in zip(free, tilt) if t <= OFF_FILM_MAX_TILT_DEG]
                free = near or [free[int(np.argmin(tilt))]]
            else:
                # the pool's first part are the images no independent observer reads: prefer them
                first = [i for i in free if image_ids[i] not in independent]
                free = first or free
            unreadable[int(free[int(rng.integers(len(free)))])] = kind
    return [FilmConditions(photometric[i], dose[i], overlap[i], enhancement[i], fields[i], encodings[i], unreadable[i])
            for i in range(n)]


@dataclass
class Film:
    """A rendered film: the stored values as written (``stored``, uint16, in the file's photometric
    interpretation), where the observers click (file pixels) and what the truth records."""

    stored: np.ndarray
    photometric: str
    click_centre: tuple[float, float]
    click_stretch_px: float
    window: tuple[float, float]
    truth: dict = field(default_factory=dict)


def _rot(v, deg):
    r = np.radians(deg)
    return np.array([[np.cos(r), -np.sin(r)], [np.sin(r), np.cos(r)]]) @ np.asarray(v, float)


def _add_solid(grid, kind, mu_per_px, bounds, *args, supersample=1):
    box = grid.box(*bounds, supersample)
    if box is None:
        return
    fn = {"tube": xray.tube_path, "ellipsoid": xray.ellipsoid_path, "arc": xray.arc_tube_path}[kind]
    grid.add(box, np.float32(mu_per_px) * fn(box[1], box[2], *args))


def _tube(grid, mu, scale, p0, d, length, r_out, r_in=(0.0, 0.0)):
    d = np.asarray(d, float) / np.hypot(*d)
    p1 = np.asarray(p0) + d * length
    r = max(r_out) + 2
    _add_solid(grid, "tube", mu / scale, (min(p0[0], p1[0]) - r, max(p0[0], p1[0]) + r,
                                          min(p0[1], p1[1]) - r, max(p0[1], p1[1]) + r), p0, d, length, r_out, r_in)


def _ellipsoid(grid, mu, scale, centre, a, b, depth_mm, angle_rad):
    r = max(a, b) + 2
    _add_solid(grid, "ellipsoid", mu, (centre[0] - r, centre[0] + r, centre[1] - r, centre[1] + r),
               centre, a, b, depth_mm, angle_rad)


def _field_map(rows, cols, centre, half, angle_deg, penumbra_px):
    """The exposed field: a rectangle (half sizes ``half``, rotated) with a soft penumbra (on a grid
    of every 4th pixel: the penumbra is wider)."""
    c, s = np.cos(np.radians(angle_deg)), np.sin(np.radians(angle_deg))

    def field(x, y):
        x, y = x - np.float32(centre[0]), y - np.float32(centre[1])
        u, v = x * np.float32(c) + y * np.float32(s), -x * np.float32(s) + y * np.float32(c)
        fu = np.clip(0.5 + (np.float32(half[0]) - np.abs(u)) / penumbra_px, 0, 1)
        return fu * np.clip(0.5 + (np.float32(half[1]) - np.abs(v)) / penumbra_px, 0, 1)

    return xray.coarse_field(rows, cols, 4, field)


def render_film(rng: np.random.Generator, *, rows: int, cols: int, spacing_mm: float, imager_spacing_mm: float,
                magnification_pct: float, angle_rad: float, click_centre, click_stretch_px: float, side: str,
                bmi: float, conditions: FilmConditions, films_cfg: Mapping, implant_cfg: Mapping) -> Film:
    """One whole film (module doc). ``click_centre`` (film pixels) and ``click_stretch_px``: where the
    observers click the body's edges (:func:`rtsa.demo.clicks.click_edges`, which spreads the clicks
    over [-stretch / 2, 3 stretch / 8] along the axis); the film places the body under them, moved
    by whole pixels (so that the clicks are the same numbers, shifted). Returns the film and where
    the clicks go on the written file (the off-film film: on the body's visible stretch).

    Draws from ``rng`` in this order: the implant, the placement, humerus, soft tissue, scapula,
    clavicle, ribs, marker, field, exposure, processing, then the detector's noise."""
    cond = conditions
    k = 1 + magnification_pct / 100.0
    scale = k / spacing_mm  # film pixels per true mm at the body's depth
    lat = -1.0 if side == "R" else 1.0  # image x of the patient's lateral (right shoulder: image left)
    a = np.array([np.sin(angle_rad), np.cos(angle_rad)])  # the body's axis, distal (y down)
    l_dir = lat * np.array([np.cos(angle_rad), -np.sin(angle_rad)])  # lateral, perpendicular to the axis
    if l_dir[0] * lat < 0:
        l_dir = -l_dir
    m_dir = -l_dir
    rb = 0.5 * HUMERAL_BODY_DIAMETER_MM * scale
    implant = draw_implant(implant_cfg, rng)
    half_h = 0.5 * implant.body_height_mm * scale

    # placement: whole pixels, so that the clicks keep their sub-pixel positions
    jitter = rng.integers(-120, 121, 2)
    target = np.array([cols / 2 + lat * 0.17 * cols, 0.42 * rows]) + jitter
    centre = np.asarray(click_centre, float)
    shift = np.round(target - centre)
    visible = float(rng.uniform(5.0, 7.0)) * scale  # the off-film film's body stretch on the film
    vis = implant.body_height_mm * scale
    if cond.unreadable == "off_film":
        # the film's top edge a few mm above the body's distal end: only that stretch is on the film
        body_c = centre + shift - click_stretch_px / 16 * a
        bottom_y = body_c[1] + half_h * a[1]
        shift[1] += np.round(visible * a[1] - bottom_y)
    centre = centre + shift
    body_c = centre - click_stretch_px / 16 * a  # the clicks' span [-s/2, 3s/8] about the body's middle
    if cond.unreadable == "off_film":
        bottom = body_c + half_h * a
        # the shorter edge's visible length, the clicks 1 mm inside it on both ends
        vis = min((bottom + sgn * rb * l_dir)[1] / a[1] for sgn in (-1.0, 1.0))
        click_stretch_px = max((vis - 2.0 * scale) * 8 / 7, 2.0)
        centre = bottom - a * (1.0 * scale + 3 * click_stretch_px / 8)
    grid = xray.Grid(rows, cols)

    # humerus around the implant: metaphysis (thin cortex, cancellous bone), then the shaft
    h_axis = _rot(a, float(rng.uniform(-3.0, 3.0)))
    gap, c_meta = float(rng.uniform(3.0, 7.0)) * scale, float(rng.uniform(1.0, 2.0)) * scale
    r_shaft, c_shaft = float(rng.uniform(11.0, 13.5)) * scale, float(rng.uniform(3.0, 4.5)) * scale
    top = body_c - half_h * a
    p0 = top - 4.0 * scale * h_axis
    meta_len = 2 * half_h + 24.0 * scale
    ro = (rb + gap, rb + 0.8 * gap)
    cort, canc = xray.MU_PER_MM["cortical"], xray.MU_PER_MM["cancellous"]
    _tube(grid, cort, scale, p0, h_axis, meta_len, ro, (ro[0] - c_meta, ro[1] - c_meta))
    _tube(grid, canc, scale, p0, h_axis, meta_len, (ro[0] - c_meta, ro[1] - c_meta))
    p1 = p0 + meta_len * h_axis
    trans = 45.0 * scale
    _tube(grid, cort, scale, p1, h_axis, trans, (ro[1], r_shaft), (ro[1] - c_meta, r_shaft - c_shaft))
    _tube(grid, canc, scale, p1, h_axis, trans, (ro[1] - c_meta, r_shaft - c_shaft))
    _tube(grid, cort, scale, p1 + trans * h_axis, h_axis, 400.0 * scale, (r_shaft, 0.9 * r_shaft),
          (r_shaft - c_shaft, 0.9 * r_shaft - c_shaft))
    tub = top + l_dir * (rb + 2.0 * scale) - a * 2.0 * scale  # greater tuberosity's remnant
    _ellipsoid(grid, 0.5 * cort, scale, tub, float(rng.uniform(10, 14)) * scale, float(rng.uniform(7, 10)) * scale,
               float(rng.uniform(18, 28)), float(np.arctan2(a[1], a[0])))

    # implant
    pts = implant.add_to(grid, body_c, a, l_dir, scale)
    cor, dome = pts["cor"], pts["dome"]

    # soft tissue (water-equivalent thickness, mm) and lungs, on a coarse grid
    fat = np.sqrt(max(bmi, 15.0) / 27.0)
    r_arm = float(rng.uniform(45.0, 58.0)) * fat
    arm_off = float(rng.uniform(4.0, 12.0))
    cap_r = (float(rng.uniform(60.0, 75.0)) * fat, float(rng.uniform(50.0, 62.0)))
    trunk_depth = float(rng.uniform(190.0, 240.0)) * fat
    lung_depth = float(rng.uniform(140.0, 180.0))
    w_mu = xray.MU_PER_MM["water"]
    arm_c = body_c + l_dir * arm_off * scale
    trunk_c = cor + np.array([-lat * 230.0, 120.0]) * scale
    lung_c = cor + np.array([-lat * 150.0, 140.0]) * scale

    def soft(x, y):
        dxa, dya = x - arm_c[0], y - arm_c[1]
        w = (dxa * h_axis[1] - dya * h_axis[0]) / scale
        t = (dxa * h_axis[0] + dya * h_axis[1]) / scale
        arm = 2 * np.sqrt(np.maximum(r_arm ** 2 - w * w, 0)) * (t > -60.0)
        dc = np.hypot((x - cor[0]) / scale / cap_r[0], (y - cor[1] + 15 * scale) / scale / cap_r[1])
        cap = 2 * cap_r[0] * np.sqrt(np.maximum(1 - dc * dc, 0))
        dt = np.hypot((x - trunk_c[0]) / scale / 190.0, (y - trunk_c[1]) / scale / 300.0)
        trunk = trunk_depth * np.sqrt(np.maximum(1 - dt * dt, 0))
        tissue = (arm ** 6 + cap ** 6 + trunk ** 6) ** (1 / 6)
        dl = np.hypot((x - lung_c[0]) / scale / 95.0, (y - lung_c[1]) / scale / 170.0)
        lung = lung_depth * np.sqrt(np.maximum(1 - dl * dl, 0))
        return w_mu * tissue + xray.MU_PER_MM["lung"] * lung

    soft_p = xray.coarse_field(rows, cols, 8, soft)
    grid.P += soft_p

    # scapula: glenoid, neck, lateral border, body, acromion, coracoid
    face = np.array([-dome[1], dome[0]])
    if face[1] < 0:
        face = -face  # along the glenoid's face, inferior
    glen_c = pts["glenoid"] - dome * 8.0 * scale
    _ellipsoid(grid, 0.6 * cort, scale, glen_c, 20.0 * scale, 9.0 * scale, float(rng.uniform(22, 30)),
               float(np.arctan2(face[1], face[0])))
    neck_c = glen_c - dome * 22.0 * scale
    neck = (24.0 * scale, 18.0 * scale, float(rng.uniform(10, 14)))
    if cond.overlap == "heavy":
        neck_c = body_c + m_dir * 0.3 * rb - a * 0.1 * half_h
        neck = (max(half_h + 8.0 * scale, 26.0 * scale), rb + 10.0 * scale, float(rng.uniform(14, 20)))
    else:
        rng.uniform(14, 20)
    _ellipsoid(grid, 0.6 * cort, scale, neck_c, neck[0], neck[1], neck[2], float(np.arctan2(a[1], a[0])))
    pole = glen_c + face * 18.0 * scale
    if cond.overlap == "none":
        border_dir = _rot(np.array([0.0, 1.0]), lat * float(rng.uniform(35.0, 50.0)))  # infero-medially
        border_start = pole
    else:
        # from just medial of the body's top, turned laterally: it crosses the medial edge 7-24 mm
        # below the top (heavy: over the neck, which covers both edges)
        border_dir = _rot(a, -lat * float(rng.uniform(10.0, 25.0)))
        border_start = top + m_dir * (rb + 5.0 * scale) - a * 5.0 * scale
    r_border = float(rng.uniform(5.0, 7.0)) * scale
    _tube(grid, cort, scale, border_start, border_dir, 150.0 * scale, (r_border, 0.8 * r_border),
          (r_border - 2.0 * scale, 0.8 * r_border - 2.0 * scale))
    body_plate = border_start + border_dir * 70.0 * scale + np.array([-lat * 55.0, 0.0]) * scale
    _ellipsoid(grid, cort, scale, body_plate, 60.0 * scale, 85.0 * scale, float(rng.uniform(3.0, 5.0)),
               float(np.arctan2(border_dir[1], border_dir[0])))
    acr = cor + np.array([lat * float(rng.uniform(0, 15)), -float(rng.uniform(28, 38))]) * scale
    _ellipsoid(grid, 0.6 * cort, scale, acr, 32.0 * scale, 10.0 * scale, float(rng.uniform(14, 22)),
               float(np.radians(rng.uniform(-15, 15))))
    cora = cor + np.array([-lat * 30.0, -18.0]) * scale
    _ellipsoid(grid, 0.6 * cort, scale, cora, 12.0 * scale, 8.0 * scale, float(rng.uniform(12, 18)),
               float(np.radians(rng.uniform(0, 180))))
    if cond.unreadable == "dense_bone":
        _ellipsoid(grid, xray.MU_PER_MM["dense_bone"], scale, body_c, half_h + 12.0 * scale, rb + 14.0 * scale,
                   float(rng.uniform(60.0, 70.0)), float(np.arctan2(a[1], a[0])))

    # clavicle (an arc from the acromion medially) and ribs (arcs medially)
    clav_r = 320.0 * scale
    clav_start = acr + np.array([-lat * 10.0, -4.0]) * scale
    clav_centre = clav_start + np.array([0.0, clav_r])
    phi0 = -np.pi / 2
    span = 150.0 * scale / clav_r
    ang = (phi0, phi0 + span) if lat < 0 else (phi0 - span, phi0)
    rc = float(rng.uniform(7.0, 9.0)) * scale
    _arc(grid, cort, scale, clav_centre, clav_r, ang, rc, rc - 2.5 * scale)
    n_ribs = int(rng.integers(5, 8))
    rib_centre = cor + np.array([-lat * 260.0, 40.0]) * scale
    for j in range(n_ribs):
        rr = (170.0 + 28.0 * j + float(rng.uniform(-6, 6))) * scale
        base = np.arctan2(-1.0, lat * 0.6)
        _arc(grid, 0.8 * cort, scale, rib_centre, rr, (base - 0.5, base + 0.5), 5.5 * scale, 3.5 * scale)

    # lead side marker in the exposed field's upper lateral corner
    size = float(rng.uniform(14.0, 20.0)) * scale
    mx = (cols - 60 - size) if lat > 0 else 60.0
    my = float(rng.uniform(40.0, 120.0))
    box = grid.box(mx, mx + size, my, my + size)
    if box is not None:
        grid.add(box, xray.MU_PER_MM["lead"] * 1.0 * xray.lead_letter(box[1], box[2], (mx, my), size, side))

    # field: the whole detector, or collimated around the shoulder
    field_map, crop = None, (0, 0, rows, cols)
    if cond.field in ("collimated", "cropped"):
        fw = float(rng.uniform(0.55, 0.8)) * cols / 2
        fh = float(rng.uniform(0.6, 0.85)) * rows / 2
        fc = np.array([body_c[0] + 0.25 * (cor[0] - body_c[0]), body_c[1] + 0.15 * rows])
        fc = np.clip(fc, [fw, fh], [cols - fw, rows - fh])
        fang = float(rng.uniform(-3.0, 3.0))
        field_map = _field_map(rows, cols, fc, (fw, fh), fang, 1.5 * scale)
        if cond.field == "cropped":
            ext = np.abs(np.array([[np.cos(np.radians(fang)), np.sin(np.radians(fang))],
                                   [np.sin(np.radians(fang)), np.cos(np.radians(fang))]])) @ np.array([fw, fh])
            margin = int(rng.integers(10, 40))
            x0, y0 = (max(int(fc[0] - ext[0]) - margin, 0), max(int(fc[1] - ext[1]) - margin, 0))
            x1, y1 = (min(int(fc[0] + ext[0]) + margin, cols), min(int(fc[1] + ext[1]) + margin, rows))
            crop = (y0, x0, y1, x1)
    else:
        rng.uniform(0.55, 0.8), rng.uniform(0.6, 0.85), rng.uniform(-3.0, 3.0), rng.integers(10, 40)

    # exposure: the dose is the quanta behind the arm's soft tissue at the body
    heel = float(rng.uniform(-0.15, 0.15))
    ref_p = float(soft_p[int(np.clip(body_c[1], 0, rows - 1)), int(np.clip(body_c[0] + lat * (rb + gap + 25 * scale),
                                                                        0, cols - 1))])
    quanta = cond.dose * np.exp(ref_p)
    m_det = k * imager_spacing_mm / spacing_mm
    focal = float(rng.uniform(*films_cfg["focal_spot_mm"]))
    exposure = xray.Exposure(
        quanta=quanta, heel=heel,
        focal_blur_px=max(focal * (m_det - 1) / 2.355 / imager_spacing_mm, 0.3),
        detector_blur_px=float(rng.uniform(0.5, 0.8)),
        scatter_fraction=float(rng.uniform(0.3, 0.8)), scatter_sigma_px=float(rng.uniform(30.0, 60.0)) / spacing_mm,
        electronic_noise=float(rng.uniform(1.0, 3.0)))
    motion = (float(rng.uniform(8.0, 14.0)) * scale, float(np.arctan2(*(_rot(m_dir, rng.uniform(-20, 20))[::-1]))))
    if cond.unreadable == "motion_blur":
        exposure = xray.Exposure(**{**exposure.__dict__, "motion_px": motion[0], "motion_angle_rad": motion[1]})
    gain_range = films_cfg["enhancement_gain"][cond.enhancement]
    gain = float(rng.uniform(*gain_range))
    processing = xray.Processing(
        hardening=float(rng.uniform(0.02, 0.06)), latitude=float(rng.uniform(0.2, 0.5)), enhancement_gain=gain,
        enhancement_sigma_px=float(rng.uniform(1.0, 3.0)) / spacing_mm,
        window_low_pct=float(rng.uniform(0.5, 2.0)), window_high_pct=float(rng.uniform(99.0, 99.9)))
    sid = float(rng.uniform(*films_cfg["sid_mm"]))
    detected = xray.expose(grid.P, exposure, field_map, rng)
    if cond.unreadable == "dense_bone":
        # the window's top below the dense bone beside the body: both sides of each edge clipped
        beside = body_c + l_dir * (rb + 7.0 * scale)
        level = np.log(quanta / max(float(np.median(detected[int(beside[1]) - 20:int(beside[1]) + 20,
                                                                 int(beside[0]) - 5:int(beside[0]) + 5])), 0.5))
        level = level / (1 + processing.hardening * level)
        processing = xray.Processing(**{**processing.__dict__, "window_high_cap": 0.85 * level, "latitude": 0.0,
                                        "enhancement_gain": 0.0})
    stored = xray.process(detected, quanta, processing, spacing_mm, field_map)
    if field_map is not None:
        stored[field_map < 0.02] = 4095  # the device's shutter: white outside the exposed field

    # a burned-in side letter (white) beside the lead marker
    bx, by = (mx - 1.6 * size) if lat > 0 else (mx + 1.6 * size), my
    box = grid.box(bx, bx + 0.6 * size, by, by + 0.6 * size)
    if box is not None:
        sl = box[0]
        stored[sl] = np.where(xray.lead_letter(box[1][0], box[2][0], (bx, by), 0.6 * size, side) > 0, 4095, stored[sl])
    y0, x0, y1, x1 = crop
    stored = stored[y0:y1, x0:x1]
    if cond.photometric == "MONOCHROME1":
        stored = (4095 - stored).astype(np.uint16)
    truth = {
        "body_height_mm": implant.body_height_mm, "glenosphere_mm": implant.glenosphere_mm,
        "glenosphere_material": "CoCrMo" if implant.metal_glenosphere else "UHMWPE",
        "stem_length_mm": implant.stem_length_mm, "screws": len(implant.screw_angles_deg),
        "sid_mm": sid, "focal_spot_mm": focal, "scatter_fraction": exposure.scatter_fraction,
        "enhancement_gain": processing.enhancement_gain, "window_high_pct": processing.window_high_pct,
        "rows": y1 - y0, "columns": x1 - x0, "body_centre_x_px": body_c[0] - x0, "body_centre_y_px": body_c[1] - y0,
        "visible_body_mm": float(vis) / scale,
    }
    return Film(stored, cond.photometric, (float(centre[0] - x0), float(centre[1] - y0)), float(click_stretch_px),
                (2048.0, 4096.0), truth)


def _arc(grid, mu, scale, centre, radius, angles, r_out, r_in):
    phis = np.linspace(angles[0], angles[1], 16)
    xs, ys = centre[0] + radius * np.cos(phis), centre[1] + radius * np.sin(phis)
    r = r_out + 2
    _add_solid(grid, "arc", mu / scale, (xs.min() - r, xs.max() + r, ys.min() - r, ys.max() + r),
               centre, radius, angles, r_out, r_in)
