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
  observers on a random subset of included images, with click noise and a per-observer bias.
* ``ground_truth.tsv`` - true magnification per image and the noise levels. Only the
  validation step and the tests read it.

Calibration (config ``demo.magnification``; thesis 4.1 and 5.1): age, sex split and
magnification mean/SD of the *included* images are matched exactly by an affine rescaling of
the drawn values; magnification rises with the BMI (body thickness), hence with weight and hardly with height,
and is slightly higher in men through a sex term.
"""

from __future__ import annotations

import datetime as dt
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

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


def render_radiograph(
    rng: np.random.Generator,
    rows: int,
    cols: int,
    width_px: float,
    angle_rad: float,
    centre: tuple[float, float],
) -> np.ndarray:
    """A 12-bit image: soft tissue, humeral shaft and the implant's bright cylindrical body.

    ``angle_rad`` is the angle of the cylinder axis from the image's vertical; ``centre`` is
    (x, y) in pixels. Edges have a 1-pixel blur (detector and display).
    """
    y, x = np.mgrid[0:rows, 0:cols].astype(np.float32)
    ux, uy = np.sin(angle_rad), np.cos(angle_rad)  # axis direction (x right, y down)
    dx, dy = x - centre[0], y - centre[1]
    along = dx * ux + dy * uy
    across = dx * uy - dy * ux

    def band(half_width, blur=1.0):
        return 1.0 / (1.0 + np.exp((np.abs(across) - half_width) / blur))

    # Soft tissue: smooth gradient and a few broad blobs.
    img = 700 + 250 * (x / cols) + 120 * np.sin(y / rows * np.pi)
    for _ in range(4):
        bx, by = rng.uniform(0, cols), rng.uniform(0, rows)
        s = rng.uniform(0.15, 0.35) * min(rows, cols)
        img += rng.uniform(80, 200) * np.exp(-((x - bx) ** 2 + (y - by) ** 2) / (2 * s * s))
    # Humeral shaft (cortical walls brighter) around the implant.
    shaft = width_px * rng.uniform(0.62, 0.72)
    img += 600 * band(shaft, 2.0) + 350 * (band(shaft, 2.0) - band(shaft - 0.12 * width_px, 2.0))
    # Metal: the cylindrical body along a stretch of the axis, tapered stem below it.
    length = rng.uniform(0.45, 0.6) * rows
    in_body = 1.0 / (1.0 + np.exp((np.abs(along) - length / 2) / 1.5))
    img += 2000 * band(width_px / 2.0) * in_body
    below = 1.0 / (1.0 + np.exp(-(along - length / 2) / 1.5))
    img += 1700 * band(0.22 * width_px) * below
    img += rng.normal(0.0, 25.0, size=img.shape)
    return np.clip(img, 0, 4095)


def click_edges(
    rng: np.random.Generator,
    width_px: float,
    angle_rad: float,
    centre: tuple[float, float],
    stretch_px: float,
    noise_px: float,
    bias_px: tuple[float, float],
    n_points: int = 2,
) -> tuple[np.ndarray, np.ndarray]:
    """Points an observer clicks on the lateral (+) and medial (-) edge, in pixels (X, Y)."""
    axis = np.array([np.sin(angle_rad), np.cos(angle_rad)])
    normal = np.array([axis[1], -axis[0]])
    out = []
    for sign, bias in ((1.0, bias_px[0]), (-1.0, bias_px[1])):
        # Observers spread their clicks along the visible edge: one point per section.
        edges = np.linspace(-stretch_px / 2, stretch_px / 2, n_points + 1)
        t = rng.uniform(edges[:-1], edges[1:] - 0.25 * (edges[1] - edges[0]))
        offset = sign * (width_px / 2.0 + bias) + rng.normal(0.0, noise_px, n_points)
        pts = np.asarray(centre) + t[:, None] * axis + offset[:, None] * normal
        out.append(pts)
    return out[0], out[1]


def generate(cfg: Mapping, seed: int, outdir: str | Path) -> dict[str, Path]:
    """Write the whole demo magnification study; return the paths written."""
    outdir = Path(outdir)
    rng = np.random.default_rng([seed, 1])  # stream 1: magnification study
    cohort = draw_cohort(cfg, rng)
    rows, cols = int(cfg["rows"]), int(cfg["columns"])
    ps, ips = float(cfg["pixel_spacing_mm"]), float(cfg["imager_pixel_spacing_mm"])
    observers = [f"ind{k + 1}" for k in range(int(cfg["n_independent_observers"]))]
    noise = float(cfg["click_noise_px"])
    bias_sd = float(cfg["observer_bias_px"])
    bias = {o: tuple(rng.normal(0.0, bias_sd, 2)) for o in [MAIN_OBSERVER, *observers]}
    included_ids = cohort.loc[cohort.status == "included", "image_id"].to_numpy()
    k = min(int(cfg["n_independent_images"]), len(included_ids))
    independent = set(rng.choice(included_ids, k, replace=False))

    dicom_dir, ann_dir = outdir / "dicom", outdir / "annotations"
    truth_rows, sheet_rows = [], []
    base_date = dt.date(2014, 1, 1)
    for row in cohort.itertuples(index=False):
        width_px = (1 + row.true_magnification_pct / 100.0) * TRUE_DIAMETER_MM / ps
        if width_px > 0.85 * min(rows, cols):
            raise ValueError("demo.magnification: image too small for the implant; raise rows/columns")
        angle = np.radians(rng.uniform(-20, 20))
        centre = (cols / 2 + rng.uniform(-0.05, 0.05) * cols, rows / 2 + rng.uniform(-0.05, 0.05) * rows)
        pixels = render_radiograph(rng, rows, cols, width_px, angle, centre)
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
            lat, med = click_edges(rng, width_px, angle, centre, stretch, noise, bias[obs])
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
                "observer_bias_sd_px": bias_sd,
            }
        )
    sheet = outdir / "radiographs.tsv"
    pd.DataFrame(sheet_rows).to_csv(sheet, sep="\t", index=False)
    truth = outdir / "ground_truth.tsv"
    pd.DataFrame(truth_rows).to_csv(truth, sep="\t", index=False, float_format="%.6f")
    return {"sheet": sheet, "dicom": dicom_dir, "annotations": ann_dir, "ground_truth": truth}
