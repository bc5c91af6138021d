"""The humeral-head changes of the indications, drawn on some demo shoulders (opensim anatomy;
config ``demo.geometry.head_changes``; docs/geometry.md, "Demo anatomy: head changes").

What the orthopaedic literature describes, and how the demo draws it (local frame: x lateral, y
anterior, z superior, mm; the true head centre at the origin, the true sphere of radius R):

* **Cuff-tear arthropathy** (CTA; Neer et al. 1983, J Bone Joint Surg Am 65:1232; Hamada grades,
  e.g. Hamada et al. 1990 and later reviews): the head migrates superiorly and articulates with the
  acromion, which wears the superior humerus round ("femoralisation": the greater tuberosity
  rounded off into the head), and in the end stage the subchondral bone of the head collapses
  (Hamada grade 5). Drawn as (1) **femoralisation**: every bone point outside the true sphere
  within ``femoralisation_deg`` of the superior pole is moved radially onto the sphere (blended
  over 3 mm of height), so the tuberosity's top continues the head's sphere; (2) **superior
  collapse**: the head flattened by a plane ``collapse_depth_mm`` below the sphere, normal to the
  superior pole tilted ``collapse_tilt_deg`` towards the neck axis (every head point beyond the
  plane is moved onto it).
* **Osteoarthritis** (OA; the Samilson-Prieto grades by the height of the inferior humeral
  osteophyte on an AP film: < 3 mm, 3-7 mm, > 7 mm; Habermeyer et al. 2017, J Shoulder Elbow
  Surg 26:2193: most osteoarthritic heads aspherical, with a longer caudal osteophyte, and a
  flattened, often decentred articular surface): drawn as (1) a **marginal osteophyte**: the bone
  in a band around the articular margin (from 5 deg inside to 20 deg outside it, seen from the
  centre) pushed radially outwards by up to ``osteophyte_mm``, largest on the inferior side of the
  neck (a "goat's beard") and a fifth of that superiorly; (2) a **flattened articular surface**:
  a plane ``flattening_mm`` below the sphere, normal to the neck axis tilted ``flattening_tilt_deg``
  posteriorly (posterior wear).

What stays true: every change moves bone of the articular cap *into* the true sphere (facets) or
adds bone only outside the articular cap's inner part (osteophytes, beyond 5 deg inside the
margin), and femoralisation moves bone onto the sphere; the part of the articular surface the
changes leave is the template's cap carried through the deformation, so **the true head sphere
stays (origin, R)**: the sphere of the intact articular surface, the head before the disease.
The changes are made on the preoperative bone, i.e. they are in the CT and on both films; the
surgeon's cut removes what lies above it, and nothing else (osteophytes below the cut stay).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace

import numpy as np
import trimesh

from rtsa.demo.opensim_anatomy import MeshHumerus, cut_and_cap, tuberosity_gap

SHAPES = ("normal", "cta", "oa")
FEMORALISATION_BLEND_MM = 3.0
OSTEOPHYTE_BAND_DEG = (-5.0, 20.0)  # from the articular margin, seen from the centre (+ = beyond it)
OSTEOPHYTE_SUPERIOR_SHARE = 0.2  # the osteophyte's height on the superior side, a share of the inferior one
HEAD_REGION_R = 1.3  # facets act on points within this many radii of the centre


@dataclass(frozen=True)
class HeadChange:
    """One shoulder's head changes (zero = not drawn)."""

    shape: str  # normal | cta | oa
    femoralisation_deg: float = 0.0  # cta: bone outside the sphere within this of the superior pole moved onto it
    collapse_depth_mm: float = 0.0  # cta: superior facet this far inside the sphere
    collapse_tilt_deg: float = 0.0  # cta: its normal, from the superior pole towards the neck axis
    osteophyte_mm: float = 0.0  # oa: largest (inferior) radial height of the marginal osteophyte
    flattening_mm: float = 0.0  # oa: articular facet this far inside the sphere
    flattening_tilt_deg: float = 0.0  # oa: its normal, from the neck axis towards posterior

    def as_truth(self) -> dict:
        return {"head_shape": self.shape, "femoralisation_deg": self.femoralisation_deg,
                "collapse_depth_mm": self.collapse_depth_mm, "collapse_tilt_deg": self.collapse_tilt_deg,
                "osteophyte_mm": self.osteophyte_mm, "flattening_mm": self.flattening_mm,
                "flattening_tilt_deg": self.flattening_tilt_deg}


def draw_change(rng: np.random.Generator, indication: str, cfg: Mapping) -> HeadChange:
    """The head change of a shoulder with this indication (config ``head_changes``): drawn on a
    share of the indication's shoulders. The draws are made whatever the outcome (a share, then
    every parameter of every kind), so the stream's later values do not depend on it."""
    u = float(rng.random())
    draws = {}
    for kind in ("cta", "oa"):
        spec = cfg[kind]
        draws[kind] = {k: float(rng.uniform(*spec[k])) for k in sorted(spec) if k not in ("share", "indications")}
    for kind in ("cta", "oa"):
        spec = cfg[kind]
        if indication in spec["indications"] and u < float(spec["share"]):
            return HeadChange(kind, **draws[kind])
    return HeadChange("normal")


def _rotate_towards(a: np.ndarray, b: np.ndarray, deg: float) -> np.ndarray:
    """Unit vector ``a`` rotated by ``deg`` towards ``b`` (in their plane)."""
    b = b - (b @ a) * a
    b /= np.linalg.norm(b)
    t = np.radians(deg)
    return np.cos(t) * a + np.sin(t) * b


def facet(v: np.ndarray, d: np.ndarray, radius: float, depth_mm: float) -> np.ndarray:
    """Head points beyond the plane ``v . d = R - depth`` moved onto it along ``d``."""
    if depth_mm <= 0:
        return v
    h = v @ d
    sel = (h > radius - depth_mm) & (np.linalg.norm(v, axis=1) < HEAD_REGION_R * radius)
    out = v.copy()
    out[sel] -= (h[sel] - (radius - depth_mm))[:, None] * d
    return out


def femoralise(v: np.ndarray, radius: float, polar_deg: float) -> np.ndarray:
    """Bone outside the sphere within ``polar_deg`` of the superior pole moved radially onto it
    (blended over FEMORALISATION_BLEND_MM of height at the region's lower edge)."""
    if polar_deg <= 0:
        return v
    dist = np.linalg.norm(v, axis=1)
    z0 = radius * np.cos(np.radians(polar_deg))
    x = np.clip((v[:, 2] - z0) / FEMORALISATION_BLEND_MM + 0.5, 0.0, 1.0)
    s = x * x * (3 - 2 * x)
    out_r = np.where(dist > radius, dist - s * (dist - radius), dist)
    return v * (out_r / np.maximum(dist, 1e-12))[:, None]


def osteophyte(v: np.ndarray, n: np.ndarray, radius: float, cap_cos: float, height_mm: float) -> np.ndarray:
    """The marginal osteophyte (module doc): radial push in the band around the margin, largest
    inferiorly."""
    if height_mm <= 0:
        return v
    dist = np.linalg.norm(v, axis=1)
    u = v / np.maximum(dist, 1e-12)[:, None]
    ang = np.degrees(np.arccos(np.clip(u @ n, -1.0, 1.0))) - np.degrees(np.arccos(cap_cos))
    lo, hi = OSTEOPHYTE_BAND_DEG
    x = np.clip((ang - lo) / (hi - lo), 0.0, 1.0)
    band = np.sin(np.pi * x) ** 2  # 0 at the band's ends, 1 in its middle
    inferior = np.array([0.0, 0.0, -1.0]) + n[2] * n  # the inferior direction about the neck axis
    inferior /= np.linalg.norm(inferior)
    perp = u - (u @ n)[:, None] * n
    perp /= np.maximum(np.linalg.norm(perp, axis=1), 1e-12)[:, None]
    c = (1.0 + perp @ inferior) / 2.0
    share = OSTEOPHYTE_SUPERIOR_SHARE + (1.0 - OSTEOPHYTE_SUPERIOR_SHARE) * c * c
    near = dist < HEAD_REGION_R * radius
    return v + (height_mm * band * share * near)[:, None] * u


def changed_vertices(v: np.ndarray, change: HeadChange, *, radius: float, neck_axis: np.ndarray,
                     cap_cos: float) -> np.ndarray:
    """The template's deformed vertices with ``change`` drawn (module doc)."""
    n = np.asarray(neck_axis, float) / np.linalg.norm(neck_axis)
    up = np.array([0.0, 0.0, 1.0])
    if change.shape == "cta":
        v = femoralise(v, radius, change.femoralisation_deg)
        v = facet(v, _rotate_towards(up, n, change.collapse_tilt_deg), radius, change.collapse_depth_mm)
    elif change.shape == "oa":
        v = osteophyte(v, n, radius, cap_cos, change.osteophyte_mm)
        posterior = np.array([0.0, -1.0, 0.0])
        v = facet(v, _rotate_towards(n, posterior, change.flattening_tilt_deg), radius, change.flattening_mm)
    elif change.shape != "normal":
        raise ValueError(f"head shape must be one of {SHAPES}, got {change.shape!r}")
    return v


def changed_humerus(hum: MeshHumerus, change: HeadChange) -> MeshHumerus:
    """The demo humerus with ``change`` drawn: its
    full bone and the CT's cut of it rebuilt, its parameters with the change and the realised
    tuberosity gap."""
    if change.shape == "normal":
        return replace(hum, params={**hum.params, **change.as_truth()})
    v = changed_vertices(np.asarray(hum.full.vertices), change, radius=hum.head_radius, neck_axis=hum.neck_normal,
                         cap_cos=hum.cap_cos)
    full = trimesh.Trimesh(v, hum.full.faces, process=False)
    mesh = cut_and_cap(full, [0, 0, 1], [0, 0, hum.z_crop])
    params = {**hum.params, **change.as_truth(),
              "tuberosity_gap_mm": tuberosity_gap(v, hum.cap_w, hum.head_radius)}
    return replace(hum, mesh=mesh, full=full, params=params)
