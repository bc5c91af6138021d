"""Synthetic geometry cohort (thesis 4.2.1, 5.2) in the formats a clinic hands over.

Deterministic from the seed. Writes, under ``outdir``:

* ``shoulders/<shoulder_id>/ct/slice_###.dcm`` - preoperative CT of the proximal humerus
  (CT Image Storage, HU via RescaleIntercept), on the demo's coarser grid (config
  ``demo.geometry.ct_pixel_mm`` x ``ct_pixel_mm`` in-plane, ``ct_slice_mm`` slices, cropped to a
  box around the humerus that also catches part of the glenoid, a separate bone);
* ``shoulders/<shoulder_id>/preop.dcm``, ``postop.dcm`` - AP radiographs (DX, as in the
  magnification study), the postoperative one showing the implant;
* ``shoulders/<shoulder_id>/preop.csv``, ``postop.csv`` - the operator's Fiji multi-point
  export (pixels; Counter 0 humerus contour, 1 clavicle contour, 2/3 lateral/medial edge of
  the humeral component's cylinder, 4/5 superior/inferior edge of the glenosphere anchor);
* ``shoulders.tsv`` - the shoulder sheet (ids, covariates, surgeon, glenosphere, file paths,
  exclusion flag);
* ``ground_truth.tsv`` - every true value. Only validation rules and tests read it.

Anatomy: a union of convex primitives in a local frame (x lateral, y anterior, z superior,
origin at the centre of the humeral head): the articular head (sphere cut by the anatomical
neck plane, whose normal sets the neck-shaft angle and the retroversion), a metaphysis
ellipsoid, the greater tuberosity (ellipsoid) and the tapered shaft. The union's signed
distance gives the CT's HU; the radiograph silhouette is the union of the primitives'
projections (each primitive is convex, so its projection is the convex hull of its projected
surface samples), which is exact for a union.

Poses and frames (docs/geometry.md): the reference frame is the preoperative radiograph at
true scale, (lateral, superior) in mm with the preoperative head centre at the origin. A
radiograph shows the humerus after an arm rotation about its longitudinal axis and an in-plane
rotation (abduction); image mm = (1 + M/100) R(gamma) p + t, with gamma = 0 for the
preoperative radiograph. The postoperative COR is the preoperative one plus d_COR, the
postoperative head-centre point of the humerus lies at COR + d_H (d_H along / perpendicular to
the postoperative humeral axis), and d_T = d_COR + d_H.
"""

from __future__ import annotations

import datetime as dt
import functools
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
import shapely

from rtsa.io.ct import write_ct_series
from rtsa.io.dicom import write_radiograph

HUMERAL_BODY_DIAMETER_MM = 36.6
ANCHOR_DIAMETER_MM = 9.0
GLENOSPHERE_RADIUS_MM = 18.0
ECCENTRIC_OFFSET_MM = 4.0
TUB = [0.58, 0.0, 0.3, 0.4, 0.43]  # tuberosity: lateral offset, height, radii (x R)
INDICATIONS = ("CTA", "OA", "PTD", "RA", "OCD", "PA")


# --------------------------------------------------------------------------------------
# Convex primitives: signed distance (approximate) and surface samples
# --------------------------------------------------------------------------------------


@dataclass
class Primitive:
    kind: str  # "ellipsoid" | "frustum"
    centre: np.ndarray
    radii: np.ndarray | None = None  # ellipsoid
    z_range: tuple[float, float] | None = None  # frustum (vertical axis through centre xy)
    r_range: tuple[float, float] | None = None  # frustum radius at z_range[0], z_range[1]
    planes: list = field(default_factory=list)  # (n, d): keep points with n.p <= d

    def sdf(self, p: np.ndarray) -> np.ndarray:
        p = np.asarray(p, float)
        if self.kind == "ellipsoid":
            q = (p - self.centre) / self.radii
            d = (np.linalg.norm(q, axis=-1) - 1.0) * self.radii.min()
        else:
            z0, z1 = self.z_range
            r0, r1 = self.r_range
            z = p[..., 2]
            t = np.clip((z - z0) / (z1 - z0), 0.0, 1.0)
            r = r0 + (r1 - r0) * t
            radial = np.hypot(p[..., 0] - self.centre[0], p[..., 1] - self.centre[1]) - r
            d = np.maximum(radial, np.maximum(z0 - z, z - z1))
        for n, off in self.planes:
            d = np.maximum(d, p @ n - off)
        return d

    def samples(self, n: int = 40) -> np.ndarray:
        """Points on the surface of the (clipped) primitive, including its cut faces."""
        if self.kind == "ellipsoid":
            u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 2 * n, endpoint=False), np.linspace(0, np.pi, n))
            s = np.stack([np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v)], -1).reshape(-1, 3)
            pts = self.centre + s * self.radii
            ext = self.radii.max()
        else:
            z0, z1 = self.z_range
            r0, r1 = self.r_range
            u, t = np.meshgrid(np.linspace(0, 2 * np.pi, 2 * n, endpoint=False), np.linspace(0, 1, n))
            r = r0 + (r1 - r0) * t
            pts = np.stack([self.centre[0] + r * np.cos(u), self.centre[1] + r * np.sin(u),
                            z0 + (z1 - z0) * t], -1).reshape(-1, 3)
            ext = max(r0, r1, (z1 - z0) / 2)
        keep = np.ones(len(pts), bool)
        for nrm, off in self.planes:
            keep &= pts @ nrm <= off + 1e-9
        pts = pts[keep]
        # cut faces: a grid on each plane, kept where inside the primitive
        faces = [pts]
        base = self.centre if self.kind == "ellipsoid" else np.array(
            [self.centre[0], self.centre[1], 0.5 * (self.z_range[0] + self.z_range[1])])
        for nrm, off in self.planes:
            a = np.cross(nrm, [1.0, 0, 0] if abs(nrm[0]) < 0.9 else [0, 1.0, 0])
            a /= np.linalg.norm(a)
            b = np.cross(nrm, a)
            foot = base + (off - base @ nrm) * nrm
            g = np.linspace(-ext, ext, 3 * n)
            ga, gb = np.meshgrid(g, g)
            q = foot + ga.reshape(-1, 1) * a + gb.reshape(-1, 1) * b
            faces.append(q[self.sdf(q) <= 1e-6])
        return np.vstack(faces)


class HumeralAxis:
    """The humeral axis of a demo humerus with ``head_centre`` and ``distal_point`` (this
    module's :class:`Humerus` and :class:`rtsa.demo.anatomy.MeshHumerus`)."""

    @property
    def axis(self) -> np.ndarray:
        """Unit vector from the head centre to the distal point."""
        d = self.distal_point - self.head_centre
        return d / np.linalg.norm(d)


@dataclass
class Humerus(HumeralAxis):
    primitives: list
    head_centre: np.ndarray  # local frame, = origin
    head_radius: float
    neck_normal: np.ndarray
    distal_point: np.ndarray  # centre of the shaft 15 mm above the crop
    z_crop: float
    params: dict

    def sdf(self, p):
        return np.min([pr.sdf(p) for pr in self.primitives], axis=0)

    def clipped(self, n, off, which=(0, 1)) -> "Humerus":
        """The humerus with primitives ``which`` (head, metaphysis) clipped to n.p <= off: the
        resection at the anatomical neck, which leaves the tuberosity and the shaft."""
        prims = [Primitive(p.kind, p.centre, p.radii, p.z_range, p.r_range,
                           [*p.planes, (n, off)] if k in which else list(p.planes))
                 for k, p in enumerate(self.primitives)]
        return Humerus(prims, self.head_centre, self.head_radius, self.neck_normal, self.distal_point,
                       self.z_crop, self.params)


def make_humerus(rng: np.random.Generator, cfg: Mapping) -> Humerus:
    """A parametric proximal humerus (local frame; mm)."""
    R = rng.uniform(*cfg["head_radius_mm"])
    nsa = rng.uniform(*cfg["neck_shaft_angle_deg"])
    retro = rng.uniform(*cfg["retroversion_deg"])
    gt = rng.uniform(*cfg["tuberosity_scale"])
    r_prox = rng.uniform(*cfg["shaft_radius_mm"])
    taper = rng.uniform(*cfg["shaft_taper"])
    length = float(cfg["ct_length_mm"])
    a = np.radians(180.0 - nsa)
    psi = np.radians(retro)
    n = np.array([-np.sin(a) * np.cos(psi), -np.sin(a) * np.sin(psi), np.cos(a)])  # neck axis, to the head
    c = np.zeros(3)
    cut = 0.3 * R
    head = Primitive("ellipsoid", c, np.full(3, R), planes=[(-n, cut)])  # keep n.p >= -cut
    m = c - 0.55 * R * n + np.array([0.0, 0.0, -0.25 * R])
    meta = Primitive("ellipsoid", m, np.array([0.72, 0.68, 1.25]) * R)
    g = np.array([m[0] + TUB[0] * R, m[1] + 0.1 * R, TUB[1] * R])
    tub = Primitive("ellipsoid", g, np.array(TUB[2:]) * R * gt)
    z_top = m[2] - 0.2 * R
    z_crop = R - length
    r_dist = max(0.55 * r_prox, r_prox * (1 - taper))
    shaft = Primitive("frustum", np.array([m[0], m[1], 0.0]), z_range=(z_crop - 5.0, z_top),
                      r_range=(r_dist, r_prox))
    crop = (np.array([0.0, 0.0, -1.0]), -z_crop)  # keep z >= z_crop
    prims = [head, meta, tub, shaft]
    for p in prims:
        p.planes.append(crop)
    distal = np.array([m[0], m[1], z_crop + 15.0])
    return Humerus(prims, c, R, n, distal, z_crop,
                   {"head_radius_mm": R, "neck_shaft_angle_deg": nsa, "retroversion_deg": retro,
                    "tuberosity_scale": gt, "shaft_radius_mm": r_prox, "shaft_taper": taper})


def _rot_axis(axis: np.ndarray, ang: float) -> np.ndarray:
    k = axis / np.linalg.norm(axis)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(ang) * kx + (1 - np.cos(ang)) * kx @ kx


def _align(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Rotation taking unit a onto unit b."""
    v = np.cross(a, b)
    s, cth = np.linalg.norm(v), float(a @ b)
    if s < 1e-12:
        return np.eye(3) if cth > 0 else _rot_axis(np.array([1.0, 0, 0]), np.pi)
    return _rot_axis(v, np.arctan2(s, cth))


def pose_matrix(hum: Humerus, arm_rotation_deg: float, abduction_deg: float) -> np.ndarray:
    """3D rotation of the humerus: about its own axis, axis to straight down, then abduction
    in the coronal plane (positive = distal end lateral)."""
    rot = _rot_axis(hum.axis, np.radians(arm_rotation_deg))
    align = _align(hum.axis, np.array([0.0, 0.0, -1.0]))
    b = np.radians(abduction_deg)
    abd = np.array([[np.cos(b), 0, -np.sin(b)], [0, 1, 0], [np.sin(b), 0, np.cos(b)]])
    return abd @ align @ rot


def silhouette(hum: Humerus, rot: np.ndarray, head_at: np.ndarray) -> shapely.Polygon:
    """Projection (lateral, superior) of the posed humerus: union of convex projections."""
    polys = []
    for p in hum.primitives:
        pts = p.samples()
        if len(pts) < 4:
            continue
        q = (pts - hum.head_centre) @ rot.T
        polys.append(shapely.MultiPoint(q[:, [0, 2]] + head_at).convex_hull)
    shape = shapely.union_all(polys)
    if shape.geom_type != "Polygon":
        shape = max(shape.geoms, key=lambda g: g.area)
    return shapely.Polygon(shape.exterior)


def clavicle_shape(rng: np.random.Generator) -> shapely.Polygon:
    """Lateral two thirds of a clavicle (lateral, superior) in mm, head centre at the origin."""
    s = np.linspace(0, 1, 60)
    length = rng.uniform(80, 95)
    ell = 14.0 - length * s
    sup = rng.uniform(30, 38) + rng.uniform(4, 9) * np.sin(np.pi * s) - rng.uniform(2, 6) * s
    w = rng.uniform(10, 13) + rng.uniform(3, 6) * np.sin(np.pi * s * 0.8 + 0.4)
    top = np.column_stack([ell, sup + w / 2])
    bot = np.column_stack([ell, sup - w / 2])
    ring = np.vstack([top, bot[::-1]])
    return shapely.Polygon(ring).buffer(2.0, quad_segs=4).buffer(-2.0, quad_segs=4)


def operator_points(poly: shapely.Polygon, n: int, noise_mm: float, rng) -> np.ndarray:
    """Points an operator clicks along an outline: spread by arclength, with noise normal to it."""
    ring = shapely.LinearRing(poly.exterior)
    length = ring.length
    t = (np.arange(n) + rng.uniform(-0.3, 0.3, n)) / n * length + rng.uniform(0, length)
    t = np.sort(t % length)
    pts = np.array([ring.interpolate(v).coords[0] for v in t])
    nxt = np.array([ring.interpolate((v + 0.5) % length).coords[0] for v in t])
    tang = nxt - pts
    tang /= np.maximum(np.linalg.norm(tang, axis=1, keepdims=True), 1e-9)
    normal = np.column_stack([tang[:, 1], -tang[:, 0]])
    out = pts + normal * rng.normal(0.0, noise_mm, (n, 1))
    if not shapely.LinearRing(out).is_simple:  # a noisy click crossed a neighbour: take it back
        out = pts + normal * np.clip(rng.normal(0.0, noise_mm, (n, 1)), -0.5 * noise_mm, 0.5 * noise_mm)
    return out


def edge_points(point, direction, half_width, t_range, n, noise_mm, rng):
    """n clicks on each of the two edges (+/- half_width) of a cylinder's projection."""
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    nrm = np.array([-d[1], d[0]])
    out = []
    for sign in (1.0, -1.0):
        edges = np.linspace(*t_range, n + 1)
        t = rng.uniform(edges[:-1], edges[1:])
        off = sign * half_width + rng.normal(0.0, noise_mm, n)
        out.append(point + t[:, None] * d + off[:, None] * nrm)
    return out[0], out[1], nrm


def edge_click_sd_true_mm(cfg: Mapping, magnification_pct: float) -> float:
    """SD of an implant-edge click at true size [mm] on a film of ``magnification_pct``: config
    ``edge_click_sd_mm`` is image mm (the same operators click the magnification study's edges,
    rtsa.demo.magnification), so at true size it is that / (1 + M/100). The bone outlines'
    tracing noise (``operator_noise_mm``) is another, larger one: a bone's edge is less sharp
    than a metal implant's."""
    sd = float(cfg["edge_click_sd_mm"])
    if not sd >= 0:
        raise ValueError(f"demo.geometry.edge_click_sd_mm must be >= 0, got {sd!r}")
    return sd / (1.0 + float(magnification_pct) / 100.0)


# --------------------------------------------------------------------------------------
# Cohort: covariates and true changes, calibrated to thesis 4.2.1 and 5.2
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


def _sexes(cfg: Mapping, rng: np.random.Generator, flagged: np.ndarray, n_pat: int) -> np.ndarray:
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


def _body(cfg: Mapping, rng: np.random.Generator, sex: np.ndarray, inc: np.ndarray,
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


def draw_cohort(cfg: Mapping, rng: np.random.Generator) -> pd.DataFrame:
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
    sex = _sexes(cfg, rng, flagged, n_pat)
    side = _sides(cfg, rng, flagged, n_flag)
    glen = _glenospheres(cfg, rng, flagged)
    surg = _surgeons(cfg, rng, flagged, n_flag)
    age, height, weight, bmi = _body(cfg, rng, sex, inc, bilateral)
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
# One shoulder
# --------------------------------------------------------------------------------------


@functools.lru_cache(maxsize=4)
def _soft_tissue(rows: int, cols: int) -> np.ndarray:
    """The radiographs' soft-tissue gradient (the same for every film of a size; read-only)."""
    img = 600.0 + 250 * np.linspace(0, 1, rows)[:, None] + 80 * np.linspace(0, 1, cols)[None, :]
    img.flags.writeable = False
    return img


def _render(rows, cols, polys_px, rng, values):
    """A 12-bit radiograph: soft-tissue gradient, filled outlines (bone, metal), noise.

    Each outline adds its value (as a 32-bit float, PIL's "F" fill) on the pixels PIL fills
    for the polygon, within the box of those pixels (elsewhere it would add 0)."""
    from PIL import Image, ImageDraw

    img = _soft_tissue(rows, cols).copy()
    for poly, val in zip(polys_px, values):
        layer = Image.new("L", (cols, rows), 0)
        ImageDraw.Draw(layer).polygon([tuple(p) for p in np.asarray(poly, float)], fill=1)
        box = layer.getbbox()
        if box is None:
            continue
        x0, y0, x1, y1 = box
        sub = img[y0:y1, x0:x1]
        np.add(sub, np.float64(np.float32(val)), out=sub, where=np.asarray(layer.crop(box)).astype(bool))
    img += rng.normal(0.0, 30.0, img.shape)
    return img


def _to_px(p_lat_sup, side, mag, gamma_deg, t_mm, spacing):
    """True (lateral, superior) mm -> image pixels (X column, Y row)."""
    p = np.asarray(p_lat_sup, float)
    x = -p[..., 0] if side == "R" else p[..., 0]  # patient's left is the image's right
    q = np.stack([x, p[..., 1]], -1)
    g = np.radians(gamma_deg)
    r = np.array([[np.cos(g), -np.sin(g)], [np.sin(g), np.cos(g)]])
    img_mm = (1 + mag / 100.0) * q @ r.T + t_mm
    return np.stack([img_mm[..., 0] / spacing, -img_mm[..., 1] / spacing], -1)


def _write_points(path, groups):
    pts, counter = [], []
    for k, g in groups:
        g = np.atleast_2d(g)
        pts.append(g)
        counter += [k] * len(g)
    pts = np.vstack(pts)
    df = pd.DataFrame({" ": np.arange(1, len(pts) + 1), "X": np.round(pts[:, 0], 2),
                       "Y": np.round(pts[:, 1], 2), "Counter": counter})
    path.parent.mkdir(parents=True, exist_ok=True)
    df.to_csv(path, index=False)


def _write_ct(ct_dir: Path, hum: Humerus, row, cfg: Mapping, rng: np.random.Generator, seed: int) -> np.ndarray:
    """The preoperative CT series: HU from the signed distance of the humerus and of part of the
    glenoid (a separate bone), with noise, on the demo's grid in a box around the humerus.

    Returns the head centre (the local origin) in patient LPS mm."""
    px, sl = float(cfg["ct_pixel_mm"]), float(cfg["ct_slice_mm"])
    R = hum.head_radius
    glenoid = Primitive("ellipsoid", np.array([-(R + 3.5 + 9.0), 0.0, -0.1 * R]), np.array([9.0, 14.0, 18.0]))
    lo = np.array([-R - 8.0, -R - 6.0, hum.z_crop])
    hi = np.array([R + 12.0, R + 6.0, R + 4.0])
    xs = np.arange(lo[0], hi[0], px)
    ys = np.arange(lo[1], hi[1], px)
    zs = np.arange(hum.z_crop + 0.5 * sl, hi[2], sl)  # first slice half a slice above the crop
    gz, gy, gx = np.meshgrid(zs, ys, xs, indexing="ij")
    loc = np.stack([gx, gy, gz], -1)
    sdf = np.minimum(hum.sdf(loc), glenoid.sdf(loc))
    hu = (float(cfg["ct_bone_hu"]) / (1 + np.exp(np.clip(sdf / 0.35, -50, 50)))
          + rng.normal(0, float(cfg["ct_noise_hu"]), sdf.shape))
    return _write_volume(ct_dir, hu, xs, ys, zs, row, rng, seed, px, sl)


def _write_volume(ct_dir: Path, hu, xs, ys, zs, row, rng: np.random.Generator, seed: int, px: float,
                  sl: float) -> np.ndarray:
    """Write a (z, y_local, x_local) HU volume as the CT series in patient LPS; return the head
    centre (the local origin) in LPS mm."""
    side = row.side
    # local -> patient LPS: x_LPS = -x_local (right arm) / +x_local (left), y_LPS = -y_local
    sx = -1.0 if side == "R" else 1.0
    table_z = rng.uniform(-300, -200)
    # write slices so that the image's columns run along +x_LPS and rows along +y_LPS
    vol = hu  # (z, y_local, x_local)
    if sx < 0:
        vol = vol[:, :, ::-1]
        x0 = -xs[-1]
    else:
        x0 = xs[0]
    vol = vol[:, ::-1, :]  # y_LPS = -y_local ascending
    y0 = -ys[-1]
    write_ct_series(ct_dir, vol, origin=(x0, y0, zs[0] + table_z), pixel_mm=px, slice_mm=sl,
                    patient_id=row.patient_id, sex=row.sex, age_years=int(row.age_years),
                    uid_seed=f"{seed}/geometry/{row.shoulder_id}/ct")
    return np.array([0.0, 0.0, table_z])  # head centre (local origin) in LPS


@dataclass
class _Poses:
    """The two radiographs' true poses (thesis 4.2.2; module doc)."""

    mpre: float  # magnification, %
    mpost: float
    rot_pre: float  # arm rotation about the humeral axis, deg
    rot_post: float
    abd_pre: float  # abduction, deg
    abd_post: float
    gamma_post: float  # in-plane (trunk) rotation of the postoperative radiograph, deg
    t_pre: np.ndarray  # placement on the detector, image mm
    t_post: np.ndarray


def _radiograph_poses(cfg: Mapping, rng: np.random.Generator, side: str, mag_range) -> _Poses:
    """Draw both radiographs' magnification, arm rotation, abduction, trunk rotation and placement."""
    mpre = float(np.clip(rng.normal(cfg["magnification_mean_pct"], cfg["magnification_sd_pct"]), *mag_range))
    ratio = rng.uniform(*cfg["postop_ratio_range"])
    mpost = float(np.clip((1 + mpre / 100) * ratio * 100 - 100, *mag_range))
    rot_pre = rng.uniform(*cfg["arm_rotation_deg"])
    # the postoperative radiograph is the one whose arm position resembles the preoperative
    # one most (thesis 4.2.2): its arm rotation differs by at most postop_rotation_change_deg
    rot_post = rot_pre + rng.uniform(-cfg["postop_rotation_change_deg"], cfg["postop_rotation_change_deg"])
    abd_pre, abd_post = rng.uniform(*cfg["abduction_deg"], 2)
    gamma_post = rng.uniform(-cfg["trunk_rotation_deg"], cfg["trunk_rotation_deg"])
    rows_px, cols_px, sp = int(cfg["rows"]), int(cfg["columns"]), float(cfg["pixel_spacing_mm"])
    fov = np.array([cols_px * sp, -rows_px * sp])

    def placement(mag, gamma):
        # true point (lateral -25, superior -45) near the image centre, plus a random shift
        c = _to_px(np.array([-25.0, -45.0]), side, mag, gamma, np.zeros(2), sp) * np.array([sp, -sp])
        return fov / 2 - c + rng.uniform(-8, 8, 2)

    t_pre, t_post = placement(mpre, 0.0), placement(mpost, gamma_post)
    return _Poses(mpre, mpost, rot_pre, rot_post, abd_pre, abd_post, gamma_post, t_pre, t_post)


@dataclass(frozen=True)
class _Projection:
    """True (lateral, superior) mm -> one radiograph's pixels (:func:`_to_px`)."""

    side: str
    mag: float
    gamma_deg: float
    t_mm: np.ndarray
    spacing: float

    def px(self, p) -> np.ndarray:
        return _to_px(p, self.side, self.mag, self.gamma_deg, self.t_mm, self.spacing)

    def outline_px(self, poly: shapely.Polygon) -> np.ndarray:
        return self.px(np.asarray(poly.exterior.coords))


@dataclass
class _PostopHumerus:
    """The humerus after surgery (true mm, preoperative COR at the origin)."""

    cor: np.ndarray  # postoperative COR = preoperative COR + d_COR
    axis: np.ndarray  # distal direction of the postoperative humeral axis
    d_h: np.ndarray  # humerus displacement: along the axis and perpendicular to it (lateral)
    head_centre: np.ndarray  # where the head centre of the humerus is: cor + d_h
    resection_mm: float  # depth of the resection at the anatomical neck
    outline: shapely.Polygon  # silhouette of the resected humerus


def _postop_humerus(hum: Humerus, row, poses: _Poses, cfg: Mapping, rng: np.random.Generator) -> _PostopHumerus:
    """Place the resected humerus: COR shifted by the true d_COR, head centre at COR + d_H."""
    cor_post = np.array([-row.true_cor_medial_mm, -row.true_cor_inferior_mm])
    b = np.radians(poses.abd_post)
    a_post = np.array([np.sin(b), -np.cos(b)])  # distal direction of the humeral axis
    n_lat = np.array([np.cos(b), np.sin(b)])  # perpendicular, lateral
    d_h = row.true_prolongation_axial_mm * a_post + row.true_prolongation_lateral_mm * n_lat
    head_centre_post = cor_post + d_h
    rot_m_post = pose_matrix(hum, poses.rot_post, poses.abd_post)
    h_res = rng.uniform(*cfg["resection_depth"]) * hum.head_radius
    resected = hum.clipped(hum.neck_normal, -h_res)
    outline = silhouette(resected, rot_m_post, head_centre_post)
    return _PostopHumerus(cor_post, a_post, d_h, head_centre_post, h_res, outline)


@dataclass
class _Implant:
    """The implant (true mm, lateral/superior) and the operator's clicks on its edges."""

    cor: np.ndarray  # centre of the glenosphere = postoperative COR
    comp_dir: np.ndarray  # axis of the humeral component (distal)
    anchor_pt: np.ndarray  # start of the anchor axis (shifted superiorly for an eccentric glenosphere)
    anchor_dir: np.ndarray  # axis of the anchor (medial)
    lat_e: np.ndarray  # clicks on the lateral / medial edge of the component's cylinder
    med_e: np.ndarray
    sup_e: np.ndarray  # clicks on the superior / inferior edge of the anchor
    inf_e: np.ndarray

    def outlines(self) -> list:
        """Glenosphere disc, cylindrical body, stem and anchor."""
        cor, comp_dir, anchor_pt, anchor_dir = self.cor, self.comp_dir, self.anchor_pt, self.anchor_dir
        glen_disc = shapely.Point(*cor).buffer(GLENOSPHERE_RADIUS_MM)
        body = shapely.LineString([cor + 4 * comp_dir, cor + 38 * comp_dir]).buffer(HUMERAL_BODY_DIAMETER_MM / 2,
                                                                                   cap_style="flat")
        stem = shapely.LineString([cor + 38 * comp_dir, cor + 110 * comp_dir]).buffer(6.0)
        anchor = shapely.LineString([anchor_pt, anchor_pt + 24 * anchor_dir]).buffer(ANCHOR_DIAMETER_MM / 2,
                                                                                     cap_style="flat")
        return [glen_disc, body, stem, anchor]


def _implant(row, post: _PostopHumerus, noise: float, cfg: Mapping, rng: np.random.Generator) -> _Implant:
    """Draw the component's tilt and the anchor's tilt, and the operator's edge clicks; ``noise``:
    their SD perpendicular to the edge at true size [mm] (:func:`edge_click_sd_true_mm`)."""
    cor_post, a_post = post.cor, post.axis
    dc = np.radians(rng.normal(0.0, float(cfg["component_tilt_sd_deg"])))
    comp_dir = np.array([[np.cos(dc), -np.sin(dc)], [np.sin(dc), np.cos(dc)]]) @ a_post
    lat_e, med_e, _ = edge_points(cor_post, comp_dir, HUMERAL_BODY_DIAMETER_MM / 2, (8.0, 34.0), 5, noise, rng)
    # which of the two edges is lateral: the one with larger lateral coordinate
    if lat_e[:, 0].mean() < med_e[:, 0].mean():
        lat_e, med_e = med_e, lat_e
    tilt = np.radians(rng.uniform(-cfg["anchor_tilt_deg"], cfg["anchor_tilt_deg"]))
    anchor_dir = np.array([-np.cos(tilt), np.sin(tilt)])  # medial
    anchor_n_sup = np.array([-anchor_dir[1], anchor_dir[0]])
    if anchor_n_sup[1] < 0:
        anchor_n_sup = -anchor_n_sup
    ecc = row.glenosphere == "eccentric"
    anchor_pt = cor_post + (ECCENTRIC_OFFSET_MM * anchor_n_sup if ecc else 0.0)
    e1, e2, _ = edge_points(anchor_pt, anchor_dir, ANCHOR_DIAMETER_MM / 2, (8.0, 22.0), 5, noise, rng)
    sup_e, inf_e = (e1, e2) if e1[:, 1].mean() > e2[:, 1].mean() else (e2, e1)
    return _Implant(cor_post, comp_dir, anchor_pt, anchor_dir, lat_e, med_e, sup_e, inf_e)


def _write_radiographs(sdir: Path, row, cfg: Mapping, rng: np.random.Generator, seed: int, pre: _Projection,
                       post: _Projection, hum_pre, hum_post, clav, implant: list) -> None:
    """Render and write both radiographs (bone, clavicle; the postoperative one with the implant)."""
    rows_px, cols_px = int(cfg["rows"]), int(cfg["columns"])
    bright = [900.0, 700.0]
    img_pre = _render(rows_px, cols_px, [pre.outline_px(hum_pre), pre.outline_px(clav)], rng, bright)
    img_post = _render(rows_px, cols_px,
                       [post.outline_px(hum_post), post.outline_px(clav)] + [post.outline_px(p) for p in implant], rng,
                       bright + [1800.0, 1800.0, 1500.0, 1800.0])
    for name, img in (("preop", img_pre), ("postop", img_post)):
        write_radiograph(sdir / f"{name}.dcm", img, patient_id=row.patient_id, sex=row.sex,
                         age_years=int(row.age_years), study_date=dt.date(2016, 1, 1),
                         pixel_spacing_mm=pre.spacing, imager_pixel_spacing_mm=float(cfg["imager_pixel_spacing_mm"]),
                         laterality=row.side, uid_seed=f"{seed}/geometry/{row.shoulder_id}/{name}")


def _write_segmentations(sdir: Path, cfg: Mapping, rng: np.random.Generator, noise: float, pre: _Projection,
                         post: _Projection, hum_pre, hum_post, clav, imp: _Implant) -> None:
    """The operator's Fiji exports (pixels): contours with click noise, the implant's edges."""
    n_hum, n_clav = int(cfg["contour_points_humerus"]), int(cfg["contour_points_clavicle"])

    def seg(poly, n, proj):
        # operator noise in mm at the object; clicks in the image get (1+M) of it
        return proj.px(operator_points(poly, n, noise, rng))

    _write_points(sdir / "preop.csv", [(0, seg(hum_pre, n_hum, pre)), (1, seg(clav, n_clav, pre))])
    _write_points(sdir / "postop.csv", [
        (0, seg(hum_post, n_hum, post)), (1, seg(clav, n_clav, post)),
        (2, post.px(imp.lat_e)), (3, post.px(imp.med_e)), (4, post.px(imp.sup_e)), (5, post.px(imp.inf_e)),
    ])


def _truth(row, poses: _Poses, post: _PostopHumerus, head_lps: np.ndarray, noise: float, hum: Humerus) -> dict:
    """The shoulder's ground-truth record (a row of ground_truth.tsv)."""
    d_t = (post.cor - 0.0) + post.d_h
    return {
        "shoulder_id": row.shoulder_id, "flagged": bool(row.flagged),
        "cor_medial_mm": row.true_cor_medial_mm, "cor_inferior_mm": row.true_cor_inferior_mm,
        "prolongation_axial_mm": row.true_prolongation_axial_mm,
        "prolongation_lateral_mm": row.true_prolongation_lateral_mm,
        "prolongation_total_mm": float(np.linalg.norm(post.d_h)),
        "change_medial_mm": float(-d_t[0]), "change_inferior_mm": float(-d_t[1]),
        "change_total_mm": float(np.linalg.norm(d_t)),
        "magnification_preop_pct": poses.mpre, "magnification_postop_pct": poses.mpost,
        "clavicle_ratio": (1 + poses.mpre / 100) / (1 + poses.mpost / 100),
        "arm_rotation_preop_deg": poses.rot_pre, "arm_rotation_postop_deg": poses.rot_post,
        "abduction_preop_deg": poses.abd_pre, "abduction_postop_deg": poses.abd_post,
        "trunk_rotation_postop_deg": poses.gamma_post, "resection_depth_mm": post.resection_mm,
        "head_centre_x_mm": head_lps[0], "head_centre_y_mm": head_lps[1], "head_centre_z_mm": head_lps[2],
        "operator_noise_mm": noise, **hum.params,
    }


def make_shoulder(row, cfg: Mapping, rng: np.random.Generator, outdir: Path, seed: int, mag_range) -> dict:
    """Write one shoulder's raw data; return its ground-truth record.

    The random draws come in a fixed order (humerus, CT noise and table height, poses,
    clavicle, resection, implant, image noise, clicks), so a shoulder's files depend on its
    own seed only."""
    sdir = outdir / "shoulders" / row.shoulder_id
    hum = make_humerus(rng, cfg)
    head_lps = _write_ct(sdir / "ct", hum, row, cfg, rng, seed)
    poses = _radiograph_poses(cfg, rng, row.side, mag_range)
    clav = clavicle_shape(rng)
    noise = float(cfg["operator_noise_mm"][row.operator])
    sp = float(cfg["pixel_spacing_mm"])
    edge_noise = edge_click_sd_true_mm(cfg, poses.mpost)
    pre = _Projection(row.side, poses.mpre, 0.0, poses.t_pre, sp)
    post = _Projection(row.side, poses.mpost, poses.gamma_post, poses.t_post, sp)
    hum_pre = silhouette(hum, pose_matrix(hum, poses.rot_pre, poses.abd_pre), np.zeros(2))
    hum_post = _postop_humerus(hum, row, poses, cfg, rng)
    imp = _implant(row, hum_post, edge_noise, cfg, rng)
    _write_radiographs(sdir, row, cfg, rng, seed, pre, post, hum_pre, hum_post.outline, clav, imp.outlines())
    _write_segmentations(sdir, cfg, rng, noise, pre, post, hum_pre, hum_post.outline, clav, imp)
    return _truth(row, poses, hum_post, head_lps, noise, hum)


def generate(cfg: Mapping, seed: int, outdir: str | Path, magnification_range_pct=None, *, model_dir=None,
             model_file=None) -> dict[str, Path]:
    """Write the whole demo geometry cohort; return the paths written.

    ``magnification_range_pct`` (min, max) bounds the drawn magnifications (the magnification
    study's observed range, so that the analysis's scan can find them); default from config.
    ``model_dir`` / ``model_file`` (config data.msk) hold the OpenSim bones that the ``opensim``
    anatomy reads (rtsa.demo.anatomy); the ``analytic`` anatomy needs neither.
    """
    outdir = Path(outdir)
    anatomy_kind = cfg["anatomy"]
    if anatomy_kind not in ("analytic", "opensim"):
        raise ValueError(f"demo.geometry.anatomy must be analytic or opensim, got {anatomy_kind!r}")
    if anatomy_kind == "analytic" and cfg["projection"] != "orthographic":
        raise ValueError("demo.geometry.projection: point_source needs demo.geometry.anatomy: opensim")
    template = None
    if anatomy_kind == "opensim":
        from rtsa.demo.anatomy import load_template

        template = load_template(str(model_dir or ""), str(model_file or ""))
    rng = np.random.default_rng([seed, 2])  # stream 2: geometry cohort
    cohort = draw_cohort(cfg, rng)
    mag_range = tuple(magnification_range_pct or cfg["magnification_range_pct"])
    truths, sheet = [], []
    only = set(cfg.get("only_shoulders") or [])
    for row in cohort.itertuples(index=False):
        srng = np.random.default_rng([seed, 2, int(row.shoulder_id[1:])])
        if only and row.shoulder_id not in only:
            continue
        if template is None:
            truths.append(make_shoulder(row, cfg, srng, outdir, seed, mag_range))
        else:
            from rtsa.demo import films

            xrng = np.random.default_rng([seed, 2, int(row.shoulder_id[1:]), 1])  # anatomy, films, cuts
            truths.append(films.make_shoulder(row, cfg, srng, xrng, outdir, seed, mag_range, template))
        base = f"shoulders/{row.shoulder_id}"
        sheet.append({
            "shoulder_id": row.shoulder_id, "patient_id": row.patient_id, "side": row.side, "sex": row.sex,
            "age_years": row.age_years, "height_cm": row.height_cm, "weight_kg": row.weight_kg,
            "bmi_kg_m2": row.bmi_kg_m2, "indication": row.indication, "surgeon": row.surgeon,
            "glenosphere": row.glenosphere, "operator": row.operator,
            "ct": f"{base}/ct", "preop_radiograph": f"{base}/preop.dcm", "postop_radiograph": f"{base}/postop.dcm",
            "preop_segmentation": f"{base}/preop.csv", "postop_segmentation": f"{base}/postop.csv",
            "exclude": "yes" if row.flagged else "no",
            "exclusion_reason": "poor radiograph quality" if row.flagged else "",
        })
    sheet_path = outdir / "shoulders.tsv"
    pd.DataFrame(sheet).to_csv(sheet_path, sep="\t", index=False)
    truth_path = outdir / "ground_truth.tsv"
    pd.DataFrame(truths).to_csv(truth_path, sep="\t", index=False, float_format="%.6f")
    return {"sheet": sheet_path, "ground_truth": truth_path, "shoulders": outdir / "shoulders"}
