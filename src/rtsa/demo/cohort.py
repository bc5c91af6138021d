"""The demo studies' patients: the rows of the sheets before any image is drawn.

* Geometry cohort (:func:`draw_geometry_cohort`; thesis 4.2.1, 5.2; config ``demo.geometry``;
  docs/geometry.md, "Demo cohort"): one row per shoulder - ids, sex, age, height, weight, BMI,
  indication, surgeon, glenosphere, operator, exclusion flag and the true COR shift and
  prolongation, calibrated to the published counts, means and SDs.
* Magnification study (:func:`draw_magnification_cohort`; thesis 4.1, 5.1; config
  ``demo.magnification``; docs/magnification.md, "Demo data"): one image per patient - sex, age,
  height, weight, exclusion status and true magnification. Age, sex split and magnification
  mean/SD of the *included* images are matched exactly by an affine rescaling of the drawn values;
  magnification rises with the BMI (body thickness), hence with weight and hardly with height, and
  is slightly higher in men through a sex term.

Each draws from the ``rng`` it is given in a fixed order (named in its docstring): changing the
order changes every demo file.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd

from rtsa.geometry import INDICATIONS  # the sheet's indications, in the order they are drawn


# --------------------------------------------------------------------------------------
# Geometry cohort: covariates and true changes, calibrated to thesis 4.2.1 and 5.2
# --------------------------------------------------------------------------------------


def _standardise(x, mask, mean, sd):
    return mean + sd * (x - x[mask].mean()) / x[mask].std(ddof=1)


def _indications(cfg: Mapping, rng: np.random.Generator, n_pat: int) -> np.ndarray:
    """Indication per shoulder: the configured counts per patient, GP01 (bilateral) CTA on both
    sides (first and last row), the others shuffled."""
    counts = dict(cfg["indication_counts"])
    ind_pat = np.array([k for k in INDICATIONS for _ in range(int(counts.get(k, 0)))], dtype=object)
    if len(ind_pat) != n_pat:
        raise ValueError(f"demo.geometry: indication counts add up to {len(ind_pat)}, not {n_pat} patients")
    rest = ind_pat.copy()
    rest = np.delete(rest, int(np.flatnonzero(rest == "CTA")[0]))
    rng.shuffle(rest)
    return np.concatenate([["CTA"], rest, ["CTA"]])


def _flagged(cfg: Mapping, rng: np.random.Generator, ind: np.ndarray, n_pat: int, n_flag: int) -> np.ndarray:
    """Flagged (excluded) shoulders: n_flag patients with a ``flag_indications`` indication, never
    the bilateral one."""
    cand = [i for i in range(1, n_pat) if ind[i] in cfg["flag_indications"]]
    flagged = np.zeros(n_pat + 1, bool)
    flagged[rng.choice(cand, n_flag, replace=False)] = True
    return flagged


def _geometry_sexes(cfg: Mapping, rng: np.random.Generator, flagged: np.ndarray, n_pat: int) -> np.ndarray:
    """Sex by patient: the included patients have exactly ``n_female_included`` women (GP01 one of
    them), the flagged ones are drawn; the bilateral patient's second shoulder (last row) repeats GP01."""
    n_female = int(cfg["n_female_included"])
    sex_pat = np.empty(n_pat, dtype=object)
    inc_pat = [i for i in range(n_pat) if not flagged[i]]
    sex_pat[:] = "M"
    women = [0] + list(rng.choice(inc_pat[1:], n_female - 1, replace=False))  # GP01 is a woman
    sex_pat[women] = "F"
    fl_idx = np.flatnonzero(flagged[:n_pat])
    sex_pat[fl_idx] = np.where(rng.random(len(fl_idx)) < 0.6, "F", "M")
    return np.concatenate([sex_pat, [sex_pat[0]]])


def _sides(cfg: Mapping, rng: np.random.Generator, flagged: np.ndarray, n_flag: int) -> np.ndarray:
    """Side: the bilateral patient R (row 0) and L (last row); ``n_left_included`` included left shoulders."""
    n_sh, inc = len(flagged), ~flagged
    side = np.full(n_sh, "R", dtype=object)
    side[-1] = "L"
    inc_idx = [i for i in range(1, n_sh - 1) if inc[i]]
    side[rng.choice(inc_idx, int(cfg["n_left_included"]) - 1, replace=False)] = "L"
    side[np.flatnonzero(flagged)] = rng.choice(["L", "R"], n_flag)
    return side


def _glenospheres(cfg: Mapping, rng: np.random.Generator, flagged: np.ndarray) -> np.ndarray:
    """Glenosphere: ``n_eccentric_included`` included shoulders eccentric, the rest concentric."""
    glen = np.full(len(flagged), "concentric", dtype=object)
    glen[rng.choice(np.flatnonzero(~flagged), int(cfg["n_eccentric_included"]), replace=False)] = "eccentric"
    return glen


def _surgeons(cfg: Mapping, rng: np.random.Generator, flagged: np.ndarray, n_flag: int) -> np.ndarray:
    """Surgeons: included counts per surgeon as configured (S5, S6 operate rarely), flagged ones drawn."""
    inc = ~flagged
    surg = np.empty(len(flagged), dtype=object)
    pool = [s for s, k in cfg["surgeon_counts_included"].items() for _ in range(int(k))]
    if len(pool) != int(inc.sum()):
        raise ValueError(f"demo.geometry: surgeon counts add up to {len(pool)}, "
                         f"not {int(inc.sum())} included shoulders")
    pool = np.array(pool, dtype=object)
    rng.shuffle(pool)
    surg[inc] = pool
    surg[flagged] = rng.choice(list(cfg["surgeon_counts_included"]), n_flag)
    return surg


def _geometry_body(cfg: Mapping, rng: np.random.Generator, sex: np.ndarray, inc: np.ndarray,
          bilateral: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Age, height, weight and BMI per shoulder; the bilateral patient's second surgery (last
    row) 1 year later, same height, BMI + 0.3."""
    n_sh = len(sex)
    age = rng.normal(size=n_sh)
    first_surgery = inc & ~(bilateral & (np.arange(n_sh) == n_sh - 1))
    age = _standardise(age, first_surgery, cfg["age_mean_years"], cfg["age_sd_years"])
    age = np.clip(np.round(age), cfg["age_min_years"], cfg["age_max_years"])
    age[-1] = age[0] + 1
    male = sex == "M"
    height = np.round(np.where(male, 175 + 7 * rng.normal(size=n_sh), 161 + 6.5 * rng.normal(size=n_sh)))
    bmi = _standardise(rng.normal(size=n_sh), inc, cfg["bmi_mean"], cfg["bmi_sd"])
    bmi = np.clip(bmi, cfg["bmi_min"], cfg["bmi_max"])
    height[-1] = height[0]
    bmi[-1] = bmi[0] + 0.3
    weight = np.round(bmi * (height / 100) ** 2, 1)
    bmi = weight / (height / 100) ** 2
    return age, height, weight, bmi


def _true_changes(cfg: Mapping, rng: np.random.Generator, inc: np.ndarray,
                  groups: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """True COR shift (medial, inferior) and prolongation (axial, lateral) per shoulder.

    The COR shift is standardised to the published mean and SD. The axial prolongation gets
    group effects: the smallest correction (least squares over the constraints) that gives the
    configured group means (``groups``: name -> mask) exactly."""
    n_sh = len(inc)
    cor_med = _standardise(rng.normal(size=n_sh), inc, cfg["cor_medial_mean_mm"], cfg["cor_medial_sd_mm"])
    cor_inf = _standardise(rng.normal(size=n_sh), inc, cfg["cor_inferior_mean_mm"], cfg["cor_inferior_sd_mm"])
    eff = cfg["prolongation_group_means_mm"]
    x = (float(cfg["prolongation_mean_mm"]) + rng.normal(0, float(cfg["prolongation_residual_sd_mm"]), n_sh))
    rows, targets = [], []
    for g, mask in groups.items():
        if g in eff:
            sel = (mask & inc).astype(float)
            rows.append(sel / sel.sum())
            targets.append(float(eff[g]))
    a = np.array(rows)
    delta, *_ = np.linalg.lstsq(a, np.array(targets) - a @ x, rcond=None)
    x = x + delta
    x = np.clip(x, 1.5, 31.0)
    lat = _standardise(-rng.gamma(4.0, 1.0, n_sh), inc, cfg["lateral_mean_mm"], cfg["lateral_sd_mm"])
    lat = np.clip(lat, 1.0, 19.0)
    return cor_med, cor_inf, x, lat


def draw_geometry_cohort(cfg: Mapping, rng: np.random.Generator) -> pd.DataFrame:
    """The cohort's shoulders: ids, covariates, exclusion flags and true changes (one row per shoulder).

    The helpers draw from ``rng`` in this order (indications, flags, sex, side, glenosphere,
    surgeon, body, true changes, operator): changing it changes every demo file."""
    n_pat = int(cfg["n_patients"])
    n_sh = n_pat + 1  # one patient operated on both sides
    n_flag = int(cfg["n_flagged"])
    pid = np.array([f"GP{i + 1:02d}" for i in range(n_pat)] + ["GP01"])
    bilateral = pid == "GP01"
    ind = _indications(cfg, rng, n_pat)
    flagged = _flagged(cfg, rng, ind, n_pat, n_flag)
    inc = ~flagged
    sex = _geometry_sexes(cfg, rng, flagged, n_pat)
    side = _sides(cfg, rng, flagged, n_flag)
    glen = _glenospheres(cfg, rng, flagged)
    surg = _surgeons(cfg, rng, flagged, n_flag)
    age, height, weight, bmi = _geometry_body(cfg, rng, sex, inc, bilateral)
    groups = {
        "F": sex == "F", "M": sex == "M", "L": side == "L", "R": side == "R",
        "eccentric": glen == "eccentric", "concentric": glen == "concentric",
        **{s: surg == s for s in ("S1", "S2", "S3", "S4")},
    }
    cor_med, cor_inf, x, lat = _true_changes(cfg, rng, inc, groups)

    ids = [f"G{i + 1:02d}" for i in range(n_sh)]
    # the bilateral patient's left shoulder is the last row; reorder so that it follows GP01
    df = pd.DataFrame({
        "shoulder_id": ids, "patient_id": pid, "side": side, "sex": sex, "age_years": age.astype(int),
        "height_cm": height.astype(int), "weight_kg": weight, "bmi_kg_m2": np.round(bmi, 2),
        "indication": ind, "surgeon": surg, "glenosphere": glen, "flagged": flagged,
        "true_cor_medial_mm": cor_med, "true_cor_inferior_mm": cor_inf,
        "true_prolongation_axial_mm": x, "true_prolongation_lateral_mm": lat,
    })
    df["operator"] = [f"O{k}" for k in rng.integers(1, int(cfg["n_operators"]) + 1, n_sh)]
    return df


# --------------------------------------------------------------------------------------
# Magnification study: patients, exclusions and true magnification, calibrated to thesis 4.1 and 5.1
# --------------------------------------------------------------------------------------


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


def _magnification_sexes(cfg: Mapping, rng: np.random.Generator, included: np.ndarray) -> np.ndarray:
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


def _magnification_body(cfg: Mapping, rng: np.random.Generator, included: np.ndarray,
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


def draw_magnification_cohort(cfg: Mapping, rng: np.random.Generator) -> pd.DataFrame:
    """Patients, exclusions and true magnification (one image per patient).

    The helpers draw from ``rng`` in this order (status, sex, age, height and weight,
    magnification): changing it changes every demo file."""
    n = int(cfg["n_images"])
    status = _statuses(cfg, rng, n)
    included = status == "included"
    sex = _magnification_sexes(cfg, rng, included)
    male = sex == "M"
    age, height, weight = _magnification_body(cfg, rng, included, male)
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
