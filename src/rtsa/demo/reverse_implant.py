"""The reverse shoulder implant on the magnification study's films: the SMR Reverse system's parts
(Lima) with their sizes, placed on one film and added to its line integrals (:mod:`rtsa.demo.xray`).

Parts (true mm; docs/magnification.md, "Demo films", gives the sources):

* **humeral body**: a titanium cylinder of diameter :data:`HUMERAL_BODY_DIAMETER_MM` (36.6 mm, the
  thesis's calibre; config ``magnification.true_diameter_mm``) and height ``body_height_mm``,
  with the recess of the reverse liner in its proximal end;
* **reverse liner** on the body: polyethylene with a metal (CoCrMo) glenosphere, or CoCrMo with a
  polyethylene glenosphere (the system's two bearings);
* **stem**: a titanium taper below the body, then a tapering stem (``stem_diameter_mm``,
  ``stem_tip_diameter_mm``, ``stem_length_mm``);
* **glenosphere**: a half ball of diameter ``glenosphere_diameters_mm``, its centre (the centre of
  rotation) above and medial of the liner;
* **baseplate** (metal back) behind the glenosphere, its central peg and ``screws`` screws into the
  glenoid.

:func:`draw_implant` draws one film's sizes and the screws' angles; :meth:`Implant.add_to` adds the
parts, placed by the body's centre, axis and the film's scale, to a :class:`rtsa.demo.xray.Grid`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from rtsa.demo.implant import HUMERAL_BODY_DIAMETER_MM
from rtsa.demo.xray import MU_PER_MM, Grid, ball_path, tube_path

LINER_RECESS_DEPTH_MM = 7.0   # depth of the liner's seat in the body's proximal end
LINER_WALL_MM = 2.5           # the body's wall around that seat
LINER_HEIGHT_MM = 5.0         # the liner above the body
TAPER_LENGTH_MM = 8.0         # the body-stem taper
COR_GAP_MM = 3.0              # the glenosphere's centre: its radius + this from the body's top centre, along the liner's axis
LINER_INCLINATION_DEG = 30.0  # the liner's axis from the body's (a neck-shaft angle of 150 deg)
BASEPLATE_DIAMETER_MM = 25.0
BASEPLATE_THICKNESS_MM = 4.0
PEG_DIAMETER_MM, PEG_LENGTH_MM = 8.0, 15.0
SCREW_DIAMETER_MM = 5.0


@dataclass(frozen=True)
class Implant:
    """One film's implant sizes (true mm) and angles; placed by :meth:`place`."""

    body_height_mm: float
    glenosphere_mm: float
    metal_glenosphere: bool          # False: polyethylene glenosphere, CoCrMo liner
    stem_diameter_mm: float
    stem_tip_diameter_mm: float
    stem_length_mm: float
    glenoid_tilt_deg: float          # the glenosphere's axis from the lateral direction
    screw_angles_deg: tuple          # each screw's angle from the peg [deg]
    screw_lengths_mm: tuple

    def place(self, centre, axis, lateral, scale: float) -> dict:
        """The parts' key points in image pixels for a body centred (mid-height) at ``centre`` with
        its distal ``axis``, the patient's ``lateral`` direction (unit, perpendicular to the axis)
        and ``scale`` pixels per true mm."""
        a, l = np.asarray(axis, float), np.asarray(lateral, float)
        m = -l
        half = 0.5 * self.body_height_mm * scale
        c = np.asarray(centre, float)
        top, bottom = c - half * a, c + half * a
        inc = np.radians(LINER_INCLINATION_DEG)
        liner_axis = -a * np.cos(inc) + m * np.sin(inc)  # from the body's top to the centre of rotation
        cor = top + liner_axis * (0.5 * self.glenosphere_mm + COR_GAP_MM) * scale
        g = np.radians(self.glenoid_tilt_deg)
        dome = np.array([[np.cos(g), -np.sin(g)], [np.sin(g), np.cos(g)]]) @ l  # the dome faces the humerus
        return {"top": top, "bottom": bottom, "cor": cor, "dome": dome, "axis": a, "lateral": l,
                "glenoid": cor - dome * (BASEPLATE_THICKNESS_MM + 1.0) * scale}

    def add_to(self, grid: Grid, centre, axis, lateral, scale: float) -> dict:
        """Add every part to ``grid`` (2 x 2 samples per pixel) and return :meth:`place`'s points."""
        pts = self.place(centre, axis, lateral, scale)
        a, dome = pts["axis"], pts["dome"]
        rb = 0.5 * HUMERAL_BODY_DIAMETER_MM * scale
        ti = MU_PER_MM["titanium"] - MU_PER_MM["cancellous"]  # the metal displaces cancellous bone
        parts = []
        # humeral body with the liner's seat in its proximal end
        recess = LINER_RECESS_DEPTH_MM * scale
        h = self.body_height_mm * scale
        parts.append(("tube", (pts["top"] + recess * a, a, h - recess, (rb, rb)), ti))
        parts.append(("tube", (pts["top"], a, recess, (rb, rb), (rb - LINER_WALL_MM * scale,) * 2), ti))
        liner_mu = MU_PER_MM["uhmwpe"] if self.metal_glenosphere else MU_PER_MM["cocrmo"]
        r_seat = rb - LINER_WALL_MM * scale
        parts.append(("tube", (pts["top"], a, recess, (r_seat, r_seat)), liner_mu))
        parts.append(("tube", (pts["top"] - LINER_HEIGHT_MM * scale * a, a, LINER_HEIGHT_MM * scale,
                               (0.92 * rb, 0.92 * rb)), liner_mu))
        # taper and stem
        rs0, rs1 = 0.5 * self.stem_diameter_mm * scale, 0.5 * self.stem_tip_diameter_mm * scale
        taper = TAPER_LENGTH_MM * scale
        parts.append(("tube", (pts["bottom"], a, taper, (0.55 * rb, rs0)), ti))
        stem0 = pts["bottom"] + taper * a
        ls = self.stem_length_mm * scale
        parts.append(("tube", (stem0, a, ls, (rs0, rs1)), ti))
        parts.append(("ball", (stem0 + ls * a, rs1, None), ti))
        # glenosphere (half ball, its flat face toward the glenoid), baseplate, peg, screws
        rg = 0.5 * self.glenosphere_mm * scale
        glen_mu = MU_PER_MM["cocrmo"] if self.metal_glenosphere else MU_PER_MM["uhmwpe"]
        parts.append(("ball", (pts["cor"], rg, dome), glen_mu))
        if not self.metal_glenosphere:  # the polyethylene glenosphere's metal connector
            parts.append(("tube", (pts["cor"] - dome * 2 * scale, dome, 14 * scale, (6 * scale, 5 * scale)), ti))
        plate0 = pts["cor"] - dome * (BASEPLATE_THICKNESS_MM + 0.5) * scale
        rp = 0.5 * BASEPLATE_DIAMETER_MM * scale
        parts.append(("tube", (plate0, dome, BASEPLATE_THICKNESS_MM * scale, (rp, rp)), ti))
        rpeg = 0.5 * PEG_DIAMETER_MM * scale
        parts.append(("tube", (plate0, -dome, PEG_LENGTH_MM * scale, (rpeg, 0.8 * rpeg)), ti))
        face = np.array([-dome[1], dome[0]])
        for k, (ang, length) in enumerate(zip(self.screw_angles_deg, self.screw_lengths_mm)):
            side = 1.0 if k % 2 == 0 else -1.0
            r = np.radians(side * ang)
            d = np.array([[np.cos(r), -np.sin(r)], [np.sin(r), np.cos(r)]]) @ (-dome)
            start = plate0 + face * side * (0.55 * rp)
            rsc = 0.5 * SCREW_DIAMETER_MM * scale
            parts.append(("tube", (start, d, length * scale, (rsc, 0.7 * rsc)), ti))
        for kind, args, mu in parts:
            _add(grid, kind, args, mu / scale)  # paths in image px, mu per mm of the object
        return pts


def _add(grid: Grid, kind: str, args, mu_per_px: float) -> None:
    """Add one solid (``mu_per_px``: attenuation per pixel of path) on its box, 2 x 2 samples."""
    if kind == "tube":
        p0, d, length, r_out = args[:4]
        r_in = args[4] if len(args) > 4 else (0.0, 0.0)
        d = np.asarray(d, float) / np.hypot(*d)
        p1 = np.asarray(p0) + d * length
        r = max(r_out) + 2
        box = grid.box(min(p0[0], p1[0]) - r, max(p0[0], p1[0]) + r, min(p0[1], p1[1]) - r, max(p0[1], p1[1]) + r, 2)
        if box is not None:
            grid.add(box, np.float32(mu_per_px) * tube_path(box[1], box[2], p0, d, length, r_out, r_in))
    else:
        centre, radius, face = args
        box = grid.box(centre[0] - radius - 2, centre[0] + radius + 2, centre[1] - radius - 2, centre[1] + radius + 2, 2)
        if box is not None:
            grid.add(box, np.float32(mu_per_px) * ball_path(box[1], box[2], centre, radius, face))


def draw_implant(cfg: Mapping, rng: np.random.Generator) -> Implant:
    """One film's implant (config ``demo.magnification.implant``). Draws in this order: body
    height, glenosphere, stem diameter, tip diameter, stem length, glenoid tilt, number of
    screws, their angles and lengths."""
    height = float(rng.uniform(*cfg["body_height_mm"]))
    glen = float(rng.choice(cfg["glenosphere_diameters_mm"]))
    stem_d = float(rng.uniform(*cfg["stem_diameter_mm"]))
    tip_d = float(min(rng.uniform(*cfg["stem_tip_diameter_mm"]), stem_d))
    stem_l = float(rng.uniform(*cfg["stem_length_mm"]))
    tilt = float(rng.uniform(-10.0, 10.0))
    n_screws = int(rng.integers(cfg["screws"][0], cfg["screws"][1] + 1))
    angles = tuple(float(v) for v in rng.uniform(15.0, 35.0, n_screws))
    lengths = tuple(float(v) for v in rng.uniform(*cfg["screw_length_mm"], n_screws))
    return Implant(height, glen, glen not in cfg["polyethylene_glenosphere_mm"], stem_d, tip_d, stem_l, tilt,
                   angles, lengths)
