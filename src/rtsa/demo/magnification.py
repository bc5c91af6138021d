"""Synthetic radiographic-magnification study in the formats a clinic hands over.

Deterministic from the seed. Writes, under ``outdir``:

* ``dicom/<image_id>.dcm`` - AP shoulder radiographs (DX, 12-bit) showing the cylindrical
  humeral body of the implant (true diameter 36.6 mm) as a bright band of projected width
  (1 + M/100) * 36.6 mm / PixelSpacing pixels at some in-plane angle, inside a humeral shaft,
  over soft tissue with noise. One file has no pixel-spacing tags (a real exclusion of the
  thesis, which the analysis must detect itself).
* ``radiographs.tsv`` - the sheet: image_id, patient_id, sex, age, height_cm, weight_kg, file,
  exclude, exclusion_reason (three images flagged for obvious arm rotation).
* ``annotations/<image_id>/<observer>.csv`` - Fiji point exports: two points on the lateral
  and two on the medial edge, by the main observer on every image and by the independent
  observers on a random subset of included images, each click off the edge by N(0, SD) with
  the SD of the geometry demo's implant-edge clicks (config ``demo.geometry.edge_click_sd_mm``,
  image mm: one population of operators; the value is calibrated to the thesis's ICC).
* ``ground_truth.tsv`` - true magnification per image and the noise levels. Only the
  validation step and the tests read it.

Calibration (config ``demo.magnification``; thesis 4.1 and 5.1): age, sex split and
magnification mean/SD of the *included* images are matched exactly by an affine rescaling of
the drawn values; magnification rises with the BMI (body thickness), hence with weight and hardly with height,
and is slightly higher in men through a sex term.
"""

from __future__ import annotations

import datetime as dt
import functools
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import ndimage

from rtsa.magnification.annotations import write_edge_annotation
from rtsa.io.dicom import write_radiograph

# the demo's implant is the thesis's (its true body diameter, config magnification.true_diameter_mm,
# which a test keeps equal)
TRUE_DIAMETER_MM = 36.6
MAIN_OBSERVER = "main"


def _calibrated(rng, draw, included, mean, sd, lo, hi, what, tries=10_000):
    """Draw, rescale so that the included values have exactly ``mean`` and ``sd``, and redraw
    the included values that fall outside [lo, hi] until none does (a seeded, hence
    deterministic, truncation of the distribution)."""
    raw = draw()
    for _ in range(tries):
        x = mean + sd * (raw - raw[included].mean()) / raw[included].std(ddof=1)
        out = included & ((x < lo) | (x > hi))
        if not out.any():
            return x
        raw = np.where(out, draw(), raw)
    raise ValueError(f"demo.magnification: cannot draw {what} with mean {mean}, SD {sd} inside [{lo}, {hi}]")


def _statuses(cfg: Mapping, rng: np.random.Generator, n: int) -> np.ndarray:
    """Per image "included", "rotation" (flagged in the sheet) or "missing_spacing" (no spacing tags)."""
    n_rot, n_spacing = int(cfg["n_rotation_flagged"]), int(cfg["n_missing_spacing"])
    n_excl = n_rot + n_spacing
    if n_excl >= n - 4:
        raise ValueError("demo.magnification: too many exclusions for the number of images")
    order = rng.permutation(n)
    status = np.array(["included"] * n, dtype=object)
    status[order[:n_rot]] = "rotation"
    status[order[n_rot:n_excl]] = "missing_spacing"
    return status


def _sexes(cfg: Mapping, rng: np.random.Generator, included: np.ndarray) -> np.ndarray:
    """Sex: exactly round(female_fraction x included) women among the included, the excluded drawn."""
    n = len(included)
    n_incl = int(included.sum())
    n_female = int(round(n_incl * float(cfg["female_fraction"])))
    sex = np.empty(n, dtype=object)
    incl_idx = np.flatnonzero(included)
    sex[incl_idx] = "M"
    sex[rng.choice(incl_idx, n_female, replace=False)] = "F"
    excl_idx = np.flatnonzero(~included)
    sex[excl_idx] = np.where(rng.random(len(excl_idx)) < float(cfg["female_fraction"]), "F", "M")
    return sex


def _body(cfg: Mapping, rng: np.random.Generator, included: np.ndarray,
          male: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Age, height and weight (rounded)."""
    n = len(included)
    # Age: normal, rescaled so that the included patients match mean and SD; redrawn until
    # every included patient lies in the published range.
    age = _calibrated(
        rng, lambda: rng.normal(size=n), included,
        float(cfg["age_mean_years"]), float(cfg["age_sd_years"]),
        float(cfg["age_min_years"]), float(cfg["age_max_years"]), "age",
    )
    age = np.clip(np.round(age), cfg["age_min_years"], cfg["age_max_years"])
    # Height and weight by sex, correlated within sex (rho 0.4).
    z1, z2 = rng.normal(size=(2, n))
    z2 = 0.4 * z1 + np.sqrt(1 - 0.4**2) * z2
    height = np.where(male, 175.0 + 7.0 * z1, 161.0 + 6.5 * z1)
    weight = np.where(male, 88.0 + 15.0 * z2, 74.0 + 14.0 * z2)
    height, weight = np.round(height), np.round(np.clip(weight, 40, 160))
    return age, height, weight


def _true_magnification(cfg: Mapping, rng: np.random.Generator, included: np.ndarray, male: np.ndarray,
                        height: np.ndarray, weight: np.ndarray) -> np.ndarray:
    """True magnification, %: linear in BMI and sex, plus individual variability, then rescaled
    so that the included images have the calibrated mean and SD (rescaling keeps the
    correlation structure)."""
    n = len(included)
    # Magnification grows with the body's thickness (object-detector distance), modelled by
    # the BMI, so it rises with weight but hardly with height.
    slope = float(cfg["bmi_slope_pct_per_kg_m2"])
    raw_sd = float(cfg["magnification_sd_pct"])
    bmi = weight / (height / 100.0) ** 2
    lin = slope * (bmi - bmi[included].mean()) + float(cfg["male_excess_pct"]) * male
    resid_sd = np.sqrt(max(raw_sd**2 - lin[included].var(ddof=1), (0.5 * raw_sd) ** 2))
    return _calibrated(
        rng, lambda: lin + rng.normal(0.0, resid_sd, n), included,
        float(cfg["magnification_mean_pct"]), raw_sd,
        float(cfg["magnification_min_pct"]), float(cfg["magnification_max_pct"]), "magnification",
    )


def draw_cohort(cfg: Mapping, rng: np.random.Generator) -> pd.DataFrame:
    """Patients, exclusions and true magnification (one image per patient).

    The helpers draw from ``rng`` in this order (status, sex, age, height and weight,
    magnification): changing it changes every demo file."""
    n = int(cfg["n_images"])
    status = _statuses(cfg, rng, n)
    included = status == "included"
    sex = _sexes(cfg, rng, included)
    male = sex == "M"
    age, height, weight = _body(cfg, rng, included, male)
    mag = _true_magnification(cfg, rng, included, male, height, weight)

    ids = [f"R{i + 1:03d}" for i in range(n)]
    return pd.DataFrame(
        {
            "image_id": ids,
            "patient_id": [f"P{i + 1:03d}" for i in range(n)],
            "sex": sex,
            "age": age.astype(int),
            "height_cm": height.astype(int),
            "weight_kg": weight.astype(int),
            "status": status,
            "true_magnification_pct": mag,
        }
    )


def _logistic(z):
    return 0.5 * (1.0 + np.tanh(0.5 * z))


def _marker(x, y, centre, size, letter):
    """A lead side marker ("L" or "R") drawn from bars: 1 inside, 0 outside."""
    u, v = (x - centre[0]) / size, (y - centre[1]) / size  # letter box [0, 0.7] x [0, 1]
    bar = lambda x0, x1, y0, y1: (u >= x0) & (u <= x1) & (v >= y0) & (v <= y1)  # noqa: E731
    mask = bar(0.0, 0.16, 0.0, 1.0)
    if letter == "L":
        mask |= bar(0.0, 0.6, 0.84, 1.0)
    else:
        mask |= bar(0.0, 0.6, 0.0, 0.16) | bar(0.44, 0.6, 0.0, 0.5) | bar(0.0, 0.6, 0.42, 0.56)
        mask |= (np.abs(u - 0.16 - (v - 0.5) * 0.9) < 0.09) & (v >= 0.5) & (v <= 1.0)
    return mask.astype(np.float32)


@functools.lru_cache(maxsize=4)
def _pixel_axes(rows: int, cols: int) -> tuple[np.ndarray, np.ndarray]:
    """Column x (1, cols) and row y (rows, 1) of ``np.mgrid[0:rows, 0:cols].astype(np.float32)``."""
    y, x = np.mgrid[0:rows, 0:1].astype(np.float32)[0], np.mgrid[0:1, 0:cols].astype(np.float32)[1]
    x.flags.writeable = y.flags.writeable = False
    return x, y


@functools.lru_cache(maxsize=4)
def _soft_tissue(rows: int, cols: int) -> np.ndarray:
    """The soft tissue's smooth gradient (float32; the same in every image of a size; read-only)."""
    y, x = np.mgrid[0:rows, 0:cols].astype(np.float32)
    img = 650 + 250 * (x / cols) + 120 * np.sin(y / rows * np.pi)
    img.flags.writeable = False
    return img


def render_radiograph(
    rng: np.random.Generator,
    rows: int,
    cols: int,
    width_px: float,
    angle_rad: float,
    centre: tuple[float, float],
) -> np.ndarray:
    """A 12-bit AP radiograph of the implanted shoulder (MONOCHROME2: bright = attenuating).

    ``angle_rad`` is the angle of the cylinder axis from the image's vertical; ``centre`` is
    (x, y) of the cylinder's axis in pixels, and its edges lie exactly ``width_px / 2`` either
    side of the axis. Drawn: soft tissue; the humerus (cortical walls, metaphysis flaring
    proximally) around the implant, slightly tilted to it; the scapula's lateral border
    overlapping it in some images; the implant's metal: the cylindrical body (path length
    through a cylinder, saturating), its proximal end with the wider metaphyseal cup, the
    glenosphere, and the stem below a conical taper; optionally a collimation edge (unexposed,
    white) and a lead side marker; then the focal spot's blur and quantum and electronic noise.
    """
    # pixel coordinates (float32): a column's x and a row's y, broadcast; an expression of x and
    # y alone is evaluated on the row / column and broadcast (the same values per pixel)
    x1, y1 = _pixel_axes(rows, cols)
    x, y = np.broadcast_to(x1, (rows, cols)), np.broadcast_to(y1, (rows, cols))
    ux, uy = np.sin(angle_rad), np.cos(angle_rad)  # axis direction (x right, y down = distal)
    dx1, dy1 = x1 - centre[0], y1 - centre[1]
    dx, dy = np.broadcast_to(dx1, (rows, cols)), np.broadcast_to(dy1, (rows, cols))
    along = dx1 * ux + dy1 * uy
    across = dx1 * uy - dy1 * ux
    r = width_px / 2.0

    # Soft tissue: smooth gradient and a few broad blobs.
    img = _soft_tissue(rows, cols).copy()
    for _ in range(4):
        bx, by = rng.uniform(0, cols), rng.uniform(0, rows)
        s = rng.uniform(0.15, 0.35) * min(rows, cols)
        img += rng.uniform(80, 200) * np.exp(-((x1 - bx) ** 2 + (y1 - by) ** 2) / (2 * s * s))

    # Body of the implant: from the proximal end a0 to the taper at a1 (centre at along 0).
    length = rng.uniform(0.45, 0.6) * rows
    a0, a1 = -length / 2, length / 2
    taper = rng.uniform(0.10, 0.18) * width_px  # length of the conical transition to the stem
    stem0, stem_slope = rng.uniform(0.40, 0.50) * r, rng.uniform(0.05, 0.12)
    half = np.where(along <= a1, r, np.where(along <= a1 + taper, r + (stem0 - r) * (along - a1) / taper,
                                             np.maximum(stem0 - stem_slope * (along - a1 - taper), 0.2 * stem0)))
    # humerus: cortical walls around the implant, the metaphysis flaring proximally; its axis
    # tilted by up to 3 deg from the component's
    tilt = np.radians(rng.uniform(-3, 3))
    b_across = across * np.cos(tilt) - along * np.sin(tilt)
    b_along = along * np.cos(tilt) + across * np.sin(tilt)
    outer = r * rng.uniform(1.08, 1.3) * (1 + 0.45 * _logistic(-(b_along - a0 - 0.2 * length) / (0.1 * length)))
    outer = outer - 0.1 * r * _logistic((b_along - a1) / (0.1 * length))
    cortex = rng.uniform(0.10, 0.16) * r
    bone = _logistic((outer - np.abs(b_across)) / 1.5)
    wall = bone - _logistic((outer - cortex - np.abs(b_across)) / 1.5)
    head = _logistic(-(b_along - a0 + 0.1 * length) / 3.0)  # the resected head ends the bone proximally
    img += (rng.uniform(350, 550) * bone + rng.uniform(250, 450) * wall) * (1 - head)
    # scapula: lateral border of the scapula overlapping the medial side in some images
    if rng.random() < 0.5:
        phi = angle_rad + np.radians(rng.uniform(15, 40)) * rng.choice([-1, 1])
        off = rng.uniform(0.3, 1.1) * r * rng.choice([-1, 1])
        img += rng.uniform(150, 300) * _logistic(((dx * np.cos(phi) - dy * np.sin(phi)) - off) / 4.0)

    # Metal: the cylinder's path length (2 sqrt(r^2 - across^2)) through the attenuating body
    # saturates within a pixel of its edge; the edge itself is area-weighted (anti-aliased).
    inside = _logistic((half - np.abs(across)) / 0.3)
    path = np.sqrt(np.clip(1.0 - (across / np.maximum(half, 1.0)) ** 2, 0.0, 1.0))
    mu_r = rng.uniform(4.0, 10.0)  # attenuation x radius: titanium alloy of this size in the display window
    metal = inside * (1 - np.exp(-mu_r * path)) * (0.88 + 0.12 * path)
    body = _logistic(-(a0 - along) / 0.5)  # distal of the proximal end
    # proximal end: the metaphyseal cup, wider than the body, narrowing to it over 0.12 w
    cup_len = rng.uniform(0.10, 0.16) * width_px
    cup_half = r * (1.0 + 0.12 * np.clip((a0 + cup_len - along) / cup_len, 0, 1))
    cup = _logistic((cup_half - np.abs(across)) / 0.3) * _logistic((along - a0 + cup_len * 0.6) / 0.5) \
        * _logistic(-(along - a0 - cup_len) / 0.5)
    metal = np.maximum(metal * body, cup)
    # glenosphere: a metal hemisphere above and medial to the cup
    gx = centre[0] - ux * (-a0 + 0.75 * width_px) + uy * rng.uniform(-0.3, 0.3) * width_px
    gy = centre[1] - uy * (-a0 + 0.75 * width_px) - ux * rng.uniform(-0.3, 0.3) * width_px
    metal = np.maximum(metal, _logistic((0.8 * r * rng.uniform(0.9, 1.1) - np.hypot(x - gx, y - gy)) / 0.5))
    img += rng.uniform(1800, 2200) * metal

    # collimation: outside a straight edge near the border nothing is exposed (white)
    if rng.random() < 0.3:
        psi = rng.uniform(0, 2 * np.pi)
        d = rng.uniform(0.32, 0.5) * min(rows, cols)
        img = np.where((dx * np.cos(psi) + dy * np.sin(psi)) > d, rng.uniform(3300, 3700), img)
    # lead side marker (L/R), brighter than the implant
    if rng.random() < 0.3:
        size = rng.uniform(0.10, 0.16) * min(rows, cols)
        mc = (rng.uniform(0.05, 0.8) * cols, rng.uniform(0.05, 0.8) * rows)
        img = np.where(_marker(x, y, mc, size, rng.choice(["L", "R"])) > 0, rng.uniform(3700, 3900), img)

    # focal-spot blur, then quantum (signal-dependent) and electronic noise at the detector
    img = ndimage.gaussian_filter(img, rng.uniform(0.7, 1.6))
    img = img + rng.normal(0.0, 1.0, size=img.shape) * np.sqrt(rng.uniform(0.4, 0.9) * img + 15.0 ** 2)
    return np.clip(img, 0, 4095)


def click_edges(
    rng: np.random.Generator,
    width_px: float,
    angle_rad: float,
    centre: tuple[float, float],
    stretch_px: float,
    noise_px: float,
    n_points: int = 2,
) -> tuple[np.ndarray, np.ndarray]:
    """Points an observer clicks on the lateral (+) and medial (-) edge, in pixels (X, Y), each
    off its edge by N(0, ``noise_px``)."""
    axis = np.array([np.sin(angle_rad), np.cos(angle_rad)])
    normal = np.array([axis[1], -axis[0]])
    out = []
    for sign in (1.0, -1.0):
        # Observers spread their clicks along the visible edge: one point per section.
        edges = np.linspace(-stretch_px / 2, stretch_px / 2, n_points + 1)
        t = rng.uniform(edges[:-1], edges[1:] - 0.25 * (edges[1] - edges[0]))
        offset = sign * width_px / 2.0 + rng.normal(0.0, noise_px, n_points)
        pts = np.asarray(centre) + t[:, None] * axis + offset[:, None] * normal
        out.append(pts)
    return out[0], out[1]


def generate(cfg: Mapping, seed: int, outdir: str | Path, *, edge_click_sd_mm: float) -> dict[str, Path]:
    """Write the whole demo magnification study; return the paths written. ``edge_click_sd_mm``:
    SD of a click perpendicular to the edge, image mm (config demo.geometry.edge_click_sd_mm,
    the same operators' clicks as the geometry demo's implant edges)."""
    outdir = Path(outdir)
    rng = np.random.default_rng([seed, 1])  # stream 1: magnification study
    cohort = draw_cohort(cfg, rng)
    rows, cols = int(cfg["rows"]), int(cfg["columns"])
    ps, ips = float(cfg["pixel_spacing_mm"]), float(cfg["imager_pixel_spacing_mm"])
    observers = [f"ind{k + 1}" for k in range(int(cfg["n_independent_observers"]))]
    if not edge_click_sd_mm >= 0:
        raise ValueError(f"demo.geometry.edge_click_sd_mm must be >= 0, got {edge_click_sd_mm!r}")
    noise = float(edge_click_sd_mm) / ps  # image mm -> pixels of these images
    included_ids = cohort.loc[cohort.status == "included", "image_id"].to_numpy()
    k = min(int(cfg["n_independent_images"]), len(included_ids))
    independent = set(rng.choice(included_ids, k, replace=False))

    dicom_dir, ann_dir = outdir / "dicom", outdir / "annotations"
    truth_rows, sheet_rows = [], []
    base_date = dt.date(2014, 1, 1)
    for i, row in enumerate(cohort.itertuples(index=False)):
        width_px = (1 + row.true_magnification_pct / 100.0) * TRUE_DIAMETER_MM / ps
        if width_px > 0.85 * min(rows, cols):
            raise ValueError("demo.magnification: image too small for the implant; raise rows/columns")
        angle = np.radians(rng.uniform(-20, 20))
        centre = (cols / 2 + rng.uniform(-0.05, 0.05) * cols, rows / 2 + rng.uniform(-0.05, 0.05) * rows)
        # each image's pixels from its own stream: the cohort and the clicks do not depend on
        # how the image is drawn
        pixels = render_radiograph(np.random.default_rng([seed, 1, i]), rows, cols, width_px, angle, centre)
        study_date = base_date + dt.timedelta(days=int(rng.integers(0, 4 * 365)))
        missing = row.status == "missing_spacing"
        fname = f"{row.image_id}.dcm"
        write_radiograph(
            dicom_dir / fname,
            pixels,
            patient_id=row.patient_id,
            sex=row.sex,
            age_years=row.age,
            study_date=study_date,
            pixel_spacing_mm=None if missing else ps,
            imager_pixel_spacing_mm=None if missing else ips,
            laterality=str(rng.choice(["L", "R"])),
            uid_seed=f"{seed}/magnification/{row.image_id}",
        )
        stretch = 0.4 * rows
        readers = [MAIN_OBSERVER] + (observers if row.image_id in independent else [])
        for obs in readers:
            lat, med = click_edges(rng, width_px, angle, centre, stretch, noise)
            write_edge_annotation(ann_dir / row.image_id / f"{obs}.csv", lat, med)
        sheet_rows.append(
            {
                "image_id": row.image_id,
                "patient_id": row.patient_id,
                "sex": row.sex,
                "age": row.age,
                "height_cm": row.height_cm,
                "weight_kg": row.weight_kg,
                "file": f"dicom/{fname}",
                "exclude": "yes" if row.status == "rotation" else "no",
                "exclusion_reason": "obvious rotation of the arm" if row.status == "rotation" else "",
            }
        )
        truth_rows.append(
            {
                "image_id": row.image_id,
                "status": row.status,
                "true_magnification_pct": row.true_magnification_pct,
                "true_detector_magnification_pct": ((1 + row.true_magnification_pct / 100) * ips / ps - 1) * 100,
                "projected_width_px": width_px,
                "axis_angle_deg": np.degrees(angle),
                "independent_subset": row.image_id in independent,
                "click_noise_px": noise,
                "click_noise_mm": float(edge_click_sd_mm),
            }
        )
    sheet = outdir / "radiographs.tsv"
    pd.DataFrame(sheet_rows).to_csv(sheet, sep="\t", index=False)
    truth = outdir / "ground_truth.tsv"
    pd.DataFrame(truth_rows).to_csv(truth, sep="\t", index=False, float_format="%.6f")
    return {"sheet": sheet, "dicom": dicom_dir, "annotations": ann_dir, "ground_truth": truth}
