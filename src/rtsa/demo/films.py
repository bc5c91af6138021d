"""Radiograph geometry of the demo (config ``demo.geometry.projection``) and the shoulder of the
``opensim`` anatomy (:mod:`rtsa.demo.anatomy`): CT from the mesh, films from its projection.

Projection (docs/geometry.md, "Demo radiographs"). Points are given in the true frame of the
preoperative radiograph: (lateral, anterior, superior) mm with the preoperative head centre at
the origin (2-column points are (lateral, superior) at the joint's depth). On the film the
patient's right is the image's left; ``q`` = the mirrored, in-plane rotated (trunk rotation
gamma, about the joint) (x, superior) coordinates.

* ``orthographic`` (the thesis's model): image mm = (1 + M/100) q + t, one magnification for
  every structure (t: the film's placement), exactly the analytic demo's mapping.
* ``point_source``: the source lies on the central ray, which hits the detector centre; the
  film's source-image distance SID is drawn from ``sid_mm``, the source-to-joint distance is
  SOD = SID / (1 + M/100) (M, the joint's magnification, drawn as for orthographic films), and
  the joint lies at ``o`` from the central ray in its plane: the nominal aim (25 mm medial and
  45 mm inferior of the head centre, as the orthographic placement) plus a per-film centring
  error ~ N(0, ``centring_sd_mm``) per axis (``centring_fixed_mm`` [[pre_x, pre_y], [post_x,
  post_y]] fixes both films' errors instead, image axes, mm in the joint's plane; the draw is still
  made, so that every other draw of the shoulder stays the same). A point at depth d (mm anterior of the joint, i.e.
  towards the source of an AP film) projects to image mm = centre + SID / (SOD - d) (o + q).
  SID and SOD are written as DistanceSourceToDetector (0018,1110) and DistanceSourceToPatient
  (0018,1111).

Films are finite (``rows`` x ``columns`` x ``pixel_spacing_mm``) and, on a share
``collimation_fraction`` of the films, collimated on the medial side at a drawn distance
(``collimation_medial_mm``, true size) from the joint; the clavicle the operator traces is its
silhouette clipped to the exposed field (the humerus always lies inside it).
"""

from __future__ import annotations

import datetime as dt
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pydicom
import shapely
from scipy import ndimage

from rtsa.demo import anatomy
from rtsa.io.dicom import write_radiograph

AIM_LAT_SUP_MM = np.array([-25.0, -45.0])  # nominal aim of the central ray / placement, true mm from the head centre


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
    trunk rotation and orthographic placements (rtsa.demo.geometry._radiograph_poses)."""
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
    fields = [(f, f.exposed_field if f.exposed_field is not None else f.film_polygon()) for f in (pre, post)]

    def shown(mesh) -> bool:
        return all(shapely.contains_xy(fd, *f.image_mm(mesh.vertices).T).all() for f, fd in fields)

    if shown(clav):
        return clav, float("nan")
    v = clav.vertices
    lo, hi = float(v[:, 0].min()), float(v[:, 0].max()) - 10.0
    if not shown(anatomy.cut_and_cap(clav, [1.0, 0.0, 0.0], [hi, 0.0, 0.0])):
        raise ValueError("the films show less than 10 mm of the clavicle")
    while hi - lo > 0.1:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if shown(anatomy.cut_and_cap(clav, [1.0, 0.0, 0.0], [mid, 0.0, 0.0])) else (mid, hi)
    c = hi + margin_mm
    return anatomy.cut_and_cap(clav, [1.0, 0.0, 0.0], [c, 0.0, 0.0]), c


def operator_trace(poly: shapely.Polygon, n: int, noise: float, shape: float, rng) -> np.ndarray:
    """An operator's clicks along an outline: irregular spacing (gaps ~ Gamma(``shape``), mean
    length / n), noise ~ N(0, ``noise``) normal to the outline (same units as ``poly``)."""
    ring = shapely.LinearRing(poly.exterior)
    length = ring.length
    out = None
    for attempt in range(20):  # an operator does not click a contour that crosses itself: redraw
        gaps = rng.gamma(shape, 1.0, n) if attempt < 19 else np.ones(n)
        t = np.sort((np.cumsum(gaps) / gaps.sum() * length + rng.uniform(0, length)) % length)
        pts = np.array([ring.interpolate(v).coords[0] for v in t])
        nxt = np.array([ring.interpolate((v + 0.5) % length).coords[0] for v in t])
        tang = nxt - pts
        tang /= np.maximum(np.linalg.norm(tang, axis=1, keepdims=True), 1e-9)
        normal = np.column_stack([tang[:, 1], -tang[:, 0]])
        scale = 1.0 if attempt < 10 else 0.5
        out = pts + normal * np.clip(rng.normal(0.0, noise, (n, 1)), -3 * scale * noise, 3 * scale * noise)
        if shapely.LinearRing(out).is_simple:
            return out
    return out


def write_distances(path: Path, film: Film) -> None:
    """Add DistanceSourceToDetector / DistanceSourceToPatient to a written point-source film."""
    if film.projection != "point_source":
        return
    ds = pydicom.dcmread(path)
    ds.DistanceSourceToDetector = round(float(film.sid), 2)
    ds.DistanceSourceToPatient = round(float(film.sod), 2)
    ds.save_as(path, enforce_file_format=True)


# --------------------------------------------------------------------------------------
# CT from the meshes
# --------------------------------------------------------------------------------------


def near_background(mask: np.ndarray, dist_mm: float, sampling) -> np.ndarray:
    """``scipy.ndimage.distance_transform_edt(mask, sampling=sampling) <= dist_mm``, without the
    whole distance map: a voxel is within ``dist_mm`` of the background (a False voxel inside
    the array, as the transform sees it) when a False voxel lies at one of the offsets whose
    distance, computed as the transform computes it, is at most ``dist_mm``."""
    mask = np.asarray(mask, bool)
    background = ~mask
    if not background.any():  # the transform's own convention for a volume without background
        return ndimage.distance_transform_edt(mask, sampling=sampling) <= dist_mm
    sampling = np.asarray(sampling, np.float64)
    reach = [int(np.floor(dist_mm / s)) + 1 for s in sampling]
    grid = np.stack(np.meshgrid(*[np.arange(-r, r + 1) for r in reach], indexing="ij"), 0).astype(np.float64)
    for ii in range(len(sampling)):
        grid[ii, ...] *= sampling[ii]
    np.multiply(grid, grid, grid)
    close = np.sqrt(np.add.reduce(grid, axis=0)) <= dist_mm
    out = background.copy()
    for off in np.argwhere(close) - np.array(reach):
        if not off.any() or (np.abs(off) >= mask.shape).any():
            continue
        dst = tuple(slice(max(0, -o), n - max(0, o)) for o, n in zip(off, mask.shape))
        src = tuple(slice(max(0, o), n - max(0, -o)) for o, n in zip(off, mask.shape))
        out[dst] |= background[src]
    return out


def ct_volume(hum: anatomy.MeshHumerus, glenoid, cfg: Mapping, rng: np.random.Generator):
    """HU volume (z, y_local, x_local) and its grid: the humerus's partial volume with a
    cortical shell (``ct_cortical_mm`` thick at ``ct_cortical_hu``) around cancellous bone
    (``ct_bone_hu``), the glenoid (``ct_bone_hu``), soft tissue 0 HU, noise ``ct_noise_hu``."""
    px, sl = float(cfg["ct_pixel_mm"]), float(cfg["ct_slice_mm"])
    b = hum.mesh.bounds
    gb = glenoid.bounds
    xs = np.arange(min(b[0, 0] - 4.0, gb[1, 0] - 6.0), b[1, 0] + 4.0, px)
    ys = np.arange(b[0, 1] - 4.0, b[1, 1] + 4.0, px)
    zs = np.arange(hum.z_crop + 0.5 * sl, hum.head_radius + 4.0, sl)  # first slice half a slice above the crop
    f_h = anatomy.coverage(hum.full.vertices, hum.full.faces, xs, ys, zs)
    f_g = anatomy.coverage(glenoid.vertices, glenoid.faces, xs, ys, zs)
    shell = near_background(f_h >= 0.5, float(cfg["ct_cortical_mm"]), (sl, px, px))
    bone = np.where(shell, float(cfg["ct_cortical_hu"]), float(cfg["ct_bone_hu"]))
    hu = f_h * bone + f_g * float(cfg["ct_bone_hu"]) + rng.normal(0.0, float(cfg["ct_noise_hu"]), f_h.shape)
    return hu, xs, ys, zs, px, sl


# --------------------------------------------------------------------------------------
# One shoulder of the opensim anatomy
# --------------------------------------------------------------------------------------


def make_shoulder(row, cfg: Mapping, rng: np.random.Generator, xrng: np.random.Generator, outdir: Path, seed: int,
                  mag_range, template: anatomy.Template) -> dict:
    """Write one shoulder's raw data from the template; return its ground-truth record.

    ``rng`` draws what the analytic demo draws (CT noise, table height, poses, implant, image
    noise, clicks) in the same order; ``xrng`` (a separate stream) the anatomy, films, cuts."""
    from rtsa.demo import geometry as g

    sdir = outdir / "shoulders" / row.shoulder_id
    hum = anatomy.make_humerus(xrng, cfg, template)
    scale = hum.params["size_scale"]
    gap = float(xrng.uniform(*cfg["glenoid_gap_mm"]))
    glenoid = anatomy.place_glenoid(template, hum, gap, scale)
    hu, xs, ys, zs, px, sl = ct_volume(hum, glenoid, cfg, rng)
    head_lps = g._write_volume(sdir / "ct", hu, xs, ys, zs, row, rng, seed, px, sl)
    poses = g._radiograph_poses(cfg, rng, row.side, mag_range)
    pre, post = draw_films(cfg, xrng, row.side, poses)
    depth_clav = float(xrng.uniform(*cfg["clavicle_depth_mm"]))
    clav = anatomy.place_clavicle(template, scale, depth_clav)
    noise = float(cfg["operator_noise_mm"][row.operator])

    # preoperative humerus: the posed mesh projected
    rot_pre = g.pose_matrix(hum, poses.rot_pre, poses.abd_pre)
    hum_pre = anatomy.silhouette_2d(pre.image_mm(hum.mesh.vertices @ rot_pre.T), hum.mesh)
    # postoperative: COR shifted by d_COR, head centre at COR + d_H, head cut at the anatomical neck
    cor_post = np.array([-row.true_cor_medial_mm, -row.true_cor_inferior_mm])
    b = np.radians(poses.abd_post)
    a_post = np.array([np.sin(b), -np.cos(b)])
    n_lat = np.array([np.cos(b), np.sin(b)])
    d_h = row.true_prolongation_axial_mm * a_post + row.true_prolongation_lateral_mm * n_lat
    head_post = cor_post + d_h
    cut_depth = float(xrng.uniform(*cfg["neck_cut_depth_mm"]))
    offset = hum.head_radius * hum.cap_cos - cut_depth  # cut plane n . p = offset
    res_mesh = anatomy.resected(hum, offset)
    rot_post = g.pose_matrix(hum, poses.rot_post, poses.abd_post)
    pts_post = res_mesh.vertices @ rot_post.T + np.array([head_post[0], 0.0, head_post[1]])
    hum_post = anatomy.silhouette_2d(post.image_mm(pts_post), res_mesh)
    post_h = g._PostopHumerus(cor_post, a_post, d_h, head_post, -offset, hum_post)
    imp = g._implant(row, post_h, g.edge_click_sd_true_mm(cfg, poses.mpost), cfg, rng)

    # clavicle: the same bone on both films; each film shows it clipped to its exposed field,
    # the operator traces it on both films as far medially as both show it
    pre = collimate(pre, cfg, xrng, hum_pre)
    post = collimate(post, cfg, xrng, hum_post)
    clav_pre, cut_pre = exposed(pre, anatomy.silhouette_2d(pre.image_mm(clav.vertices), clav))
    clav_post, cut_post = exposed(post, anatomy.silhouette_2d(post.image_mm(clav.vertices), clav))
    traced, lat_cut = common_clavicle(clav, pre, post)
    trace_pre = anatomy.silhouette_2d(pre.image_mm(traced.vertices), traced)
    trace_post = anatomy.silhouette_2d(post.image_mm(traced.vertices), traced)

    _write_films(sdir, row, cfg, rng, seed, pre, post, hum_pre, hum_post, clav_pre, clav_post, imp)
    shape = float(cfg["click_spacing_shape"])
    n_hum, n_clav = int(cfg["contour_points_humerus"]), int(cfg["contour_points_clavicle"])

    def seg(poly, n, film):
        return film.to_px(operator_trace(poly, n, noise * (1 + film.mag / 100.0), shape, rng))

    g._write_points(sdir / "preop.csv", [(0, seg(hum_pre, n_hum, pre)), (1, seg(trace_pre, n_clav, pre))])
    g._write_points(sdir / "postop.csv", [
        (0, seg(hum_post, n_hum, post)), (1, seg(trace_post, n_clav, post)),
        (2, post.px(imp.lat_e)), (3, post.px(imp.med_e)), (4, post.px(imp.sup_e)), (5, post.px(imp.inf_e)),
    ])
    truth = g._truth(row, poses, post_h, head_lps, noise, hum)
    d_c = clav.vertices[:, 1].mean()
    m_cl_pre, m_cl_post = float(pre.magnification_at(d_c)), float(post.magnification_at(d_c))
    truth.update({
        "anatomy": "opensim", "projection": cfg["projection"],
        "clavicle_ratio": m_cl_pre / m_cl_post,
        "joint_ratio": (1 + poses.mpre / 100) / (1 + poses.mpost / 100),
        "head_sphere_x_mm": 0.0, "head_sphere_y_mm": 0.0, "head_sphere_z_mm": 0.0,  # local frame = true sphere centre
        "neck_axis_x": hum.neck_normal[0], "neck_axis_y": hum.neck_normal[1], "neck_axis_z": hum.neck_normal[2],
        "humeral_axis_x": hum.axis[0], "humeral_axis_y": hum.axis[1], "humeral_axis_z": hum.axis[2],
        "glenoid_gap_mm": gap, "neck_cut_depth_mm": cut_depth,
        "clavicle_depth_mm": depth_clav, "clavicle_mean_depth_mm": float(d_c),
        "clavicle_cut_preop": bool(cut_pre), "clavicle_cut_postop": bool(cut_post),
        "clavicle_traced_to_lateral_mm": lat_cut,
        "collimated_preop": pre.exposed_field is not None, "collimated_postop": post.exposed_field is not None,
    })
    for name, f in (("preop", pre), ("postop", post)):
        truth.update({f"sid_{name}_mm": f.sid, f"sod_{name}_mm": f.sod,
                      f"centring_{name}_x_mm": float(f.offset[0]), f"centring_{name}_y_mm": float(f.offset[1]),
                      f"clavicle_magnification_{name}": float(f.magnification_at(d_c))})
    return truth


def _write_films(sdir: Path, row, cfg: Mapping, rng, seed: int, pre: Film, post: Film, hum_pre, hum_post,
                 clav_pre, clav_post, imp) -> None:
    """Render and write both radiographs (bone, clavicle, implant; unexposed field bright)."""
    from rtsa.demo import geometry as g

    rows_px, cols_px = int(cfg["rows"]), int(cfg["columns"])
    bright = [900.0, 700.0]

    def ring(film, poly):
        return film.to_px(np.asarray(poly.exterior.coords))

    def unexposed(film):
        if film.exposed_field is None:
            return []
        rest = film.film_polygon().difference(film.exposed_field)
        return [] if rest.is_empty else [ring(film, max(shapely.get_parts(rest), key=lambda q: q.area))]

    implant_img = [shapely.Polygon(post.image_mm(np.asarray(p.exterior.coords))) for p in imp.outlines()]
    u_pre, u_post = unexposed(pre), unexposed(post)
    img_pre = g._render(rows_px, cols_px, [ring(pre, hum_pre), ring(pre, clav_pre)] + u_pre, rng,
                        bright + [1500.0] * len(u_pre))
    img_post = g._render(rows_px, cols_px, [ring(post, hum_post), ring(post, clav_post)]
                         + [ring(post, p) for p in implant_img] + u_post, rng,
                         bright + [1800.0, 1800.0, 1500.0, 1800.0] + [1500.0] * len(u_post))
    for name, img, film in (("preop", img_pre, pre), ("postop", img_post, post)):
        path = sdir / f"{name}.dcm"
        write_radiograph(path, img, patient_id=row.patient_id, sex=row.sex,
                         age_years=int(row.age_years), study_date=dt.date(2016, 1, 1),
                         pixel_spacing_mm=film.spacing, imager_pixel_spacing_mm=float(cfg["imager_pixel_spacing_mm"]),
                         laterality=row.side, uid_seed=f"{seed}/geometry/{row.shoulder_id}/{name}")
        write_distances(path, film)
