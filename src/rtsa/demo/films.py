"""The demo's radiographs: where each film shows the shoulder and how its pixels are drawn.

Poses and frames (thesis 4.2.2; docs/geometry.md). The reference frame is the preoperative
radiograph at true scale, (lateral, superior) in mm with the preoperative head centre at the
origin. A radiograph shows the humerus after an arm rotation about its longitudinal axis and an
in-plane rotation (abduction; :func:`rtsa.demo.pose.pose_matrix`), drawn with both films'
magnifications, the postoperative film's trunk rotation gamma and their placements on the detector
(:func:`draw_poses`). The postoperative COR is the preoperative one plus d_COR, the postoperative
head-centre point of the humerus lies at COR + d_H (d_H along / perpendicular to the postoperative
humeral axis), and d_T = d_COR + d_H.

Projection (config ``demo.geometry.projection``; docs/geometry.md, "Demo radiographs"). Points are
given in the true frame of the preoperative radiograph: (lateral, anterior, superior) mm with the
preoperative head centre at the origin (2-column points are (lateral, superior) at the joint's
depth). On the film the patient's right is the image's left; ``q`` = the mirrored, in-plane
rotated (trunk rotation gamma, about the joint) (x, superior) coordinates.

* ``orthographic`` (the thesis's model): image mm = (1 + M/100) q + t, one magnification for
  every structure (t: the film's placement). The analytic anatomy's films are :class:`Projection`
  (:func:`to_px`), the opensim anatomy's :class:`Film`, which maps orthographic points the same way.
* ``point_source`` (opensim anatomy only): the source lies on the central ray, which hits the
  detector centre; the film's source-image distance SID is drawn from ``sid_mm``, the
  source-to-joint distance is SOD = SID / (1 + M/100) (M, the joint's magnification, drawn as for
  orthographic films), and the joint lies at ``o`` from the central ray in its plane: the nominal
  aim (25 mm medial and 45 mm inferior of the head centre, as the orthographic placement) plus a
  per-film centring error ~ N(0, ``centring_sd_mm``) per axis (``centring_fixed_mm`` [[pre_x,
  pre_y], [post_x, post_y]] fixes both films' errors instead, image axes, mm in the joint's plane;
  the draw is still made, so that every other draw of the shoulder stays the same). A point at
  depth d (mm anterior of the joint, i.e. towards the source of an AP film) projects to image mm =
  centre + SID / (SOD - d) (o + q). SID and SOD are written as DistanceSourceToDetector (0018,1110)
  and DistanceSourceToPatient (0018,1111) (:func:`rtsa.demo.writers.write_shoulder_film`).

Films are finite (``rows`` x ``columns`` x ``pixel_spacing_mm``) and, on a share
``collimation_fraction`` of the opensim anatomy's films, collimated on the medial side at a drawn
distance (``collimation_medial_mm``, true size) from the joint; the clavicle the operator traces is
its silhouette clipped to the exposed field (the humerus always lies inside it).

Pixels: the geometry study's films fill the outlines (bone, clavicle, implant; the unexposed field)
over a soft-tissue gradient, with noise (:func:`render_outlines`). :func:`render_radiograph` draws
a 512 x 512 crop around the implant's cylindrical body in a humerus: the magnification study's
earlier films, kept as a renderer for the tests of the automatic reading; the study's films are
whole radiographs now (:mod:`rtsa.demo.shoulder_film`).
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import shapely
from scipy import ndimage

from rtsa.demo.xray import lead_letter

AIM_LAT_SUP_MM = np.array([-25.0, -45.0])  # nominal aim of the central ray / placement, true mm from the head centre
BONE_VALUES = [900.0, 700.0]  # humerus, clavicle (added to the soft tissue)
IMPLANT_VALUES = [1800.0, 1800.0, 1500.0, 1800.0]  # glenosphere, body, stem, anchor (Implant.outlines)
UNEXPOSED_VALUE = 1500.0


# --------------------------------------------------------------------------------------
# Poses and the analytic anatomy's orthographic projection
# --------------------------------------------------------------------------------------


@dataclass
class Poses:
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


def draw_poses(cfg: Mapping, rng: np.random.Generator, side: str, mag_range) -> Poses:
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
        c = to_px(AIM_LAT_SUP_MM, side, mag, gamma, np.zeros(2), sp) * np.array([sp, -sp])
        return fov / 2 - c + rng.uniform(-8, 8, 2)

    t_pre, t_post = placement(mpre, 0.0), placement(mpost, gamma_post)
    return Poses(mpre, mpost, rot_pre, rot_post, abd_pre, abd_post, gamma_post, t_pre, t_post)


def to_px(p_lat_sup, side, mag, gamma_deg, t_mm, spacing):
    """True (lateral, superior) mm -> image pixels (X column, Y row)."""
    p = np.asarray(p_lat_sup, float)
    x = -p[..., 0] if side == "R" else p[..., 0]  # patient's left is the image's right
    q = np.stack([x, p[..., 1]], -1)
    g = np.radians(gamma_deg)
    r = np.array([[np.cos(g), -np.sin(g)], [np.sin(g), np.cos(g)]])
    img_mm = (1 + mag / 100.0) * q @ r.T + t_mm
    return np.stack([img_mm[..., 0] / spacing, -img_mm[..., 1] / spacing], -1)


@dataclass(frozen=True)
class Projection:
    """True (lateral, superior) mm -> one radiograph's pixels (:func:`to_px`)."""

    side: str
    mag: float
    gamma_deg: float
    t_mm: np.ndarray
    spacing: float

    def px(self, p) -> np.ndarray:
        return to_px(p, self.side, self.mag, self.gamma_deg, self.t_mm, self.spacing)

    def outline_px(self, poly: shapely.Polygon) -> np.ndarray:
        return self.px(np.asarray(poly.exterior.coords))


# --------------------------------------------------------------------------------------
# The opensim anatomy's films: orthographic or point source, collimation
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Film:
    """True-frame points -> one film's image mm and pixels (module doc)."""

    side: str
    mag: float  # magnification of the joint [%]
    gamma_deg: float
    t_mm: np.ndarray  # orthographic placement (image mm of the joint)
    spacing: float
    projection: str  # orthographic | point_source
    rows: int
    columns: int
    sid: float = float("nan")  # source-image distance [mm]
    sod: float = float("nan")  # source-joint distance [mm]
    offset: np.ndarray = field(default_factory=lambda: np.zeros(2))  # joint from the central ray, in the joint's plane [mm] (image axes)
    exposed_field: shapely.Polygon | None = None  # exposed field (image mm); None = the whole film

    def q(self, p) -> tuple[np.ndarray, np.ndarray]:
        p = np.atleast_2d(np.asarray(p, float))
        lat, sup = p[:, 0], p[:, -1]
        depth = p[:, 1] if p.shape[1] == 3 else np.zeros(len(p))
        x = -lat if self.side == "R" else lat
        g = np.radians(self.gamma_deg)
        r = np.array([[np.cos(g), -np.sin(g)], [np.sin(g), np.cos(g)]])
        return np.stack([x, sup], -1) @ r.T, depth

    def magnification_at(self, depth) -> np.ndarray:
        """Magnification factor (image / true size) of a point at ``depth`` mm anterior of the joint."""
        depth = np.asarray(depth, float)
        if self.projection == "orthographic":
            return np.full(depth.shape, 1 + self.mag / 100.0)
        return self.sid / (self.sod - depth)

    def image_mm(self, p) -> np.ndarray:
        q, depth = self.q(p)
        if self.projection == "orthographic":
            return (1 + self.mag / 100.0) * q + self.t_mm
        centre = np.array([self.columns * self.spacing / 2, -self.rows * self.spacing / 2])
        return centre + self.magnification_at(depth)[:, None] * (self.offset + q)

    def to_px(self, img_mm) -> np.ndarray:
        img_mm = np.atleast_2d(img_mm)
        return np.stack([img_mm[:, 0] / self.spacing, -img_mm[:, 1] / self.spacing], -1)

    def px(self, p) -> np.ndarray:
        return self.to_px(self.image_mm(p))

    def film_polygon(self) -> shapely.Polygon:
        w, h = self.columns * self.spacing, self.rows * self.spacing
        return shapely.box(0.0, -h, w, 0.0)


def draw_films(cfg: Mapping, xrng: np.random.Generator, side: str, poses) -> tuple[Film, Film]:
    """Both films' projection geometry (module doc); ``poses``: the drawn magnifications,
    trunk rotation and orthographic placements (:func:`draw_poses`)."""
    kind = cfg["projection"]
    if kind not in ("orthographic", "point_source"):
        raise ValueError(f"demo.geometry.projection must be orthographic or point_source, got {kind!r}")
    common = dict(side=side, spacing=float(cfg["pixel_spacing_mm"]), projection=kind, rows=int(cfg["rows"]),
                  columns=int(cfg["columns"]))
    fixed = cfg.get("centring_fixed_mm")
    if fixed is not None and np.shape(fixed) != (2, 2):
        raise ValueError(f"demo.geometry.centring_fixed_mm must be [[pre_x, pre_y], [post_x, post_y]] or null, got {fixed!r}")
    films = []
    for i, (mag, gamma, t) in enumerate(((poses.mpre, 0.0, poses.t_pre), (poses.mpost, poses.gamma_post, poses.t_post))):
        sid = float(xrng.uniform(*cfg["sid_mm"]))
        err = xrng.normal(0.0, float(cfg["centring_sd_mm"]), 2)  # drawn even when fixed: the stream stays the same
        if fixed is not None:
            err = np.asarray(fixed[i], float)
        film = Film(mag=mag, gamma_deg=gamma, t_mm=np.asarray(t), **common)
        if kind == "point_source":
            aim = Film(mag=0.0, gamma_deg=gamma, t_mm=np.zeros(2), **{**common, "projection": "orthographic"})
            offset = -aim.image_mm(AIM_LAT_SUP_MM)[0] + err
            film = Film(mag=mag, gamma_deg=gamma, t_mm=np.asarray(t), sid=sid, sod=sid / (1 + mag / 100.0),
                        offset=offset, **common)
        films.append(film)
    return films[0], films[1]


def collimate(film: Film, cfg: Mapping, xrng: np.random.Generator, humerus_img: shapely.Polygon) -> Film:
    """On a share ``collimation_fraction`` of the films, a medial collimation edge at a drawn
    distance from the joint (moved medially if it would cut the humerus)."""
    if xrng.random() >= float(cfg["collimation_fraction"]):
        return film
    dist = xrng.uniform(*cfg["collimation_medial_mm"])
    joint = film.image_mm(np.zeros((1, 2)))[0]
    medial = -1.0 if film.side == "L" else 1.0  # image x of the medial direction
    edge = joint[0] + medial * dist * film.magnification_at(0.0)
    hum_x = np.asarray(humerus_img.exterior.coords)[:, 0]
    edge = max(edge, hum_x.max() + 5.0) if medial > 0 else min(edge, hum_x.min() - 5.0)
    whole = film.film_polygon()
    x0, y0, x1, y1 = whole.bounds
    half = shapely.box(x0, y0, edge, y1) if medial > 0 else shapely.box(edge, y0, x1, y1)
    return Film(**{**film.__dict__, "exposed_field": half.intersection(whole)})


def exposed(film: Film, poly: shapely.Polygon) -> tuple[shapely.Polygon, bool]:
    """The part of ``poly`` (image mm) on the exposed field; and whether it was cut."""
    field = film.exposed_field if film.exposed_field is not None else film.film_polygon()
    inside = poly.intersection(field)
    if inside.is_empty:
        raise ValueError("the clavicle lies outside the film")
    if inside.geom_type != "Polygon":
        inside = max(shapely.get_parts(inside), key=lambda g: g.area)
    cut = inside.area < poly.area - 1e-6
    return shapely.Polygon(inside.exterior), cut


def common_clavicle(clav, pre: Film, post: Film, margin_mm: float = 2.0):
    """The clavicle as far medially as both films show it: cut by the plane lateral = c (patient
    frame), ``margin_mm`` lateral of the most medial plane that leaves the rest of the bone on both
    exposed fields (bisection to 0.1 mm); the whole bone when both show all of it.
    Returns (closed mesh, c or NaN)."""
    # here, not at the top: only the opensim anatomy's jobs import trimesh
    from rtsa.demo.opensim_anatomy import cut_and_cap

    fields = [(f, f.exposed_field if f.exposed_field is not None else f.film_polygon()) for f in (pre, post)]

    def shown(mesh) -> bool:
        return all(shapely.contains_xy(fd, *f.image_mm(mesh.vertices).T).all() for f, fd in fields)

    if shown(clav):
        return clav, float("nan")
    v = clav.vertices
    lo, hi = float(v[:, 0].min()), float(v[:, 0].max()) - 10.0
    if not shown(cut_and_cap(clav, [1.0, 0.0, 0.0], [hi, 0.0, 0.0])):
        raise ValueError("the films show less than 10 mm of the clavicle")
    while hi - lo > 0.1:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if shown(cut_and_cap(clav, [1.0, 0.0, 0.0], [mid, 0.0, 0.0])) else (mid, hi)
    c = hi + margin_mm
    return cut_and_cap(clav, [1.0, 0.0, 0.0], [c, 0.0, 0.0]), c



# --------------------------------------------------------------------------------------
# Pixels: the geometry study's films
# --------------------------------------------------------------------------------------


@functools.lru_cache(maxsize=4)
def _outline_soft_tissue(rows: int, cols: int) -> np.ndarray:
    """The radiographs' soft-tissue gradient (the same for every film of a size; read-only)."""
    img = 600.0 + 250 * np.linspace(0, 1, rows)[:, None] + 80 * np.linspace(0, 1, cols)[None, :]
    img.flags.writeable = False
    return img


def render_outlines(rows, cols, polys_px, rng, values):
    """A 12-bit radiograph: soft-tissue gradient, filled outlines (bone, metal), noise.

    Each outline adds its value (as a 32-bit float, PIL's "F" fill) on the pixels PIL fills
    for the polygon, within the box of those pixels (elsewhere it would add 0)."""
    from PIL import Image, ImageDraw

    img = _outline_soft_tissue(rows, cols).copy()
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


def projection_images(rows: int, cols: int, pre: Projection, post: Projection, hum_pre, hum_post, clav,
                      implant: list, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Both radiographs of the analytic anatomy (true-mm outlines: bone, clavicle; the
    postoperative one with the implant's), the preoperative drawn first."""
    img_pre = render_outlines(rows, cols, [pre.outline_px(hum_pre), pre.outline_px(clav)], rng, BONE_VALUES)
    img_post = render_outlines(rows, cols,
                               [post.outline_px(hum_post), post.outline_px(clav)] + [post.outline_px(p) for p in implant],
                               rng, BONE_VALUES + IMPLANT_VALUES)
    return img_pre, img_post


def film_images(rows: int, cols: int, pre: Film, post: Film, hum_pre, hum_post, clav_pre, clav_post, implant: list,
                rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Both radiographs of the opensim anatomy (image-mm outlines of bone and clavicle, the
    implant's true-mm outlines; the unexposed field bright), the preoperative drawn first."""

    def ring(film, poly):
        return film.to_px(np.asarray(poly.exterior.coords))

    def unexposed(film):
        if film.exposed_field is None:
            return []
        rest = film.film_polygon().difference(film.exposed_field)
        return [] if rest.is_empty else [ring(film, max(shapely.get_parts(rest), key=lambda q: q.area))]

    implant_img = [shapely.Polygon(post.image_mm(np.asarray(p.exterior.coords))) for p in implant]
    u_pre, u_post = unexposed(pre), unexposed(post)
    img_pre = render_outlines(rows, cols, [ring(pre, hum_pre), ring(pre, clav_pre)] + u_pre, rng,
                              BONE_VALUES + [UNEXPOSED_VALUE] * len(u_pre))
    img_post = render_outlines(rows, cols, [ring(post, hum_post), ring(post, clav_post)]
                               + [ring(post, p) for p in implant_img] + u_post, rng,
                               BONE_VALUES + IMPLANT_VALUES + [UNEXPOSED_VALUE] * len(u_post))
    return img_pre, img_post


# --------------------------------------------------------------------------------------
# Pixels: the magnification study's radiographs
# --------------------------------------------------------------------------------------


def _logistic(z):
    return 0.5 * (1.0 + np.tanh(0.5 * z))


@functools.lru_cache(maxsize=4)
def _pixel_axes(rows: int, cols: int) -> tuple[np.ndarray, np.ndarray]:
    """Column x (1, cols) and row y (rows, 1) of ``np.mgrid[0:rows, 0:cols].astype(np.float32)``."""
    y, x = np.mgrid[0:rows, 0:1].astype(np.float32)[0], np.mgrid[0:1, 0:cols].astype(np.float32)[1]
    x.flags.writeable = y.flags.writeable = False
    return x, y


@functools.lru_cache(maxsize=4)
def _implant_soft_tissue(rows: int, cols: int) -> np.ndarray:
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
    img = _implant_soft_tissue(rows, cols).copy()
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
        img = np.where(lead_letter(x, y, mc, size, rng.choice(["L", "R"])) > 0, rng.uniform(3700, 3900), img)

    # focal-spot blur, then quantum (signal-dependent) and electronic noise at the detector
    img = ndimage.gaussian_filter(img, rng.uniform(0.7, 1.6))
    img = img + rng.normal(0.0, 1.0, size=img.shape) * np.sqrt(rng.uniform(0.4, 0.9) * img + 15.0 ** 2)
    return np.clip(img, 0, 4095)
