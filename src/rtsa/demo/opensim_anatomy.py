"""Demo anatomy from a real bone shape: the OpenSim model's humerus, scapula and clavicle.

(config ``demo.geometry.anatomy: opensim``; docs/geometry.md, "Demo anatomy".)

Template (built once per job from ``data.msk.model_dir``, never copied into the repository):

* ``Geometry/humerus.vtp`` (OpenSim: y up, metres, 309 points) -> mm in the demo's local
  frame (x lateral, y anterior, z superior; ``x = z_os, y = x_os, z = y_os``), its seams
  closed (points closer than 1.5 mm merged), cut 200 mm below the top of the head and capped
  (the distal end, which has holes, is never in a CT), refined by Loop subdivision
  (three steps: ~1.8 mm edges, smooth outlines and sections).
* The articular cap: starting from a sphere fitted to the top 25 mm, the vertices within
  1 mm of the sphere whose normal points away from the centre and that lie within 80 deg of
  the cap's direction, the sphere refitted to them (six rounds). Its centre becomes the origin
  of the local frame; its radius R0, its axis (the neck axis n0: mean direction of the cap
  vertices from the centre) and its margin (cos of the cap's half-angle: 5th percentile of
  n0 . u over the cap) are the template's head.
* The greater tuberosity: the highest vertex lateral of the head (x > 0) outside the cap's
  transition zone.
* The glenoid: the scapula mesh (``scapula.vtp``, not closed) as placed by the model's default
  pose relative to the glenohumeral centre; its glenoid region (vertices within 24 mm of the
  model's ``Glenoid_Center`` marker, up to 14 mm medial of it) as a closed convex hull.
* The clavicle (``clavicle.vtp``, closed once its seams are merged) as placed by the model's
  default pose relative to the glenohumeral centre.

Per shoulder (:func:`make_humerus`), deformations that keep the head a sphere:

1. overall size: uniform scale ``s`` about the head centre (``size_scale``);
2. head cap (weight ``w``: 1 within the cap's half-angle, smooth to 0 over the next 20 deg and
   beyond 1.15-1.5 R from the centre): rotation about the head centre taking the neck axis to
   the drawn neck-shaft angle and retroversion (scaled by ``w``), then radial scaling about the
   centre to the drawn head radius (scaled by ``w``). Both map the cap's sphere onto a sphere
   with the same centre: the TRUE head sphere is (origin, drawn radius);
3. greater tuberosity: a smooth bump (Gaussian of 0.45 R around the tuberosity's apex,
   zero on the cap) raising it so that its top lies the drawn gap below the head's apex.

The neck-shaft angle is the angle between the neck axis and the humeral axis (head centre ->
centroid of the shaft section 15 mm above the CT's distal end, the same axis as the analytic
demo's and the truth's); the retroversion is the neck axis's azimuth about the humeral axis,
from medial (-x) towards posterior (-y).

CT (:func:`ct_volume`): each voxel's share inside the humerus and the glenoid (:func:`coverage`), a
cortical shell around cancellous bone, noise. The films (:mod:`rtsa.demo.films`) project the meshes'
outlines (:func:`silhouette_2d`).
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import shapely
import trimesh
from scipy import ndimage
from scipy.spatial import ConvexHull, cKDTree

from rtsa.demo.pose import HumeralAxis
from rtsa.errors import InputDataError
from rtsa.geometry.sphere import fit_sphere
from rtsa.io.vtp import read_vtp

TEMPLATE_LENGTH_MM = 200.0  # template kept this far below the top of the head
SUBDIVISIONS = 3
CAP_TOL_MM = 1.0
CAP_BLEND_DEG = 20.0
GT_SIGMA = 0.45  # x head radius


# --------------------------------------------------------------------------------------
# Mesh utilities
# --------------------------------------------------------------------------------------


def merge_close(points: np.ndarray, tris: np.ndarray, tol: float) -> trimesh.Trimesh:
    """A mesh with the points closer than ``tol`` merged (closes seams), degenerate faces dropped."""
    par = np.arange(len(points))

    def find(a):
        while par[a] != a:
            par[a] = par[par[a]]
            a = par[a]
        return a

    for a, b in sorted(cKDTree(points).query_pairs(tol)):
        ra, rb = find(a), find(b)
        if ra != rb:
            par[max(ra, rb)] = min(ra, rb)
    root = np.array([find(a) for a in range(len(points))])
    m = trimesh.Trimesh(points, root[tris], process=True)
    m.update_faces(m.nondegenerate_faces())
    m.update_faces(m.unique_faces())
    m.remove_unreferenced_vertices()
    return m


def _loop_edges(g, comp) -> list | None:
    """``networkx.find_cycle(g.subgraph(comp))`` (None without a cycle). A component in which
    every node has one successor and one predecessor is one cycle, which find_cycle returns
    from its first node (the subgraph's first node, as find_cycle iterates them) along the
    successors: that is followed here directly; other components go to find_cycle."""
    import networkx as nx

    sub = g.subgraph(comp)
    succ, pred = g.succ, g.pred
    if all(len(succ[n]) == 1 and len(pred[n]) == 1 for n in comp):
        start = next(sub.nbunch_iter())
        edges, a = [], start
        while True:
            b = next(iter(succ[a]))
            edges.append((a, b))
            if b == start:
                return edges
            a = b
    try:
        return nx.find_cycle(sub)
    except nx.NetworkXNoCycle:
        return None


def cut_and_cap(mesh: trimesh.Trimesh, normal, origin) -> trimesh.Trimesh:
    """The part of ``mesh`` on the side (p - origin).normal >= 0, each cut loop closed by a fan
    from its centroid (the shaft's sections are star-shaped about it)."""
    import networkx as nx

    cut = trimesh.intersections.slice_mesh_plane(mesh, np.asarray(normal, float), np.asarray(origin, float))
    cut.merge_vertices()
    edges = cut.edges[trimesh.grouping.group_rows(cut.edges_sorted, require_count=1)]
    g = nx.DiGraph()
    g.add_edges_from(edges)
    verts, faces = [cut.vertices], [cut.faces]
    k = len(cut.vertices)
    for comp in nx.weakly_connected_components(g):
        cyc = _loop_edges(g, comp)
        if cyc is None:
            continue
        loop = [a for a, _ in cyc]
        verts.append(cut.vertices[loop].mean(axis=0, keepdims=True))
        faces.append(np.array([[b, a, k] for a, b in cyc]))
        k += 1
    out = trimesh.Trimesh(np.vstack(verts), np.vstack(faces), process=True)
    if _inside_out(out):
        out.invert()
    return out


def _inside_out(mesh: trimesh.Trimesh) -> bool:
    """``mesh.volume < 0``: the sign of the signed volume from the triple products of the faces,
    which agrees with trimesh's integral unless the volume is within rounding of zero (then
    trimesh's own is used); without trimesh's full mass properties (inertia, centre)."""
    tri = mesh.triangles
    vol = np.einsum("ij,ij->", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])) / 6.0
    scale = float(np.ptp(mesh.vertices, axis=0).max()) if len(mesh.vertices) else 0.0
    if not abs(vol) > 1e-6 * scale ** 3:
        return bool(mesh.volume < 0)
    return bool(vol < 0)


def _smoothstep(x):
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3 - 2 * x)


def _rot(axis, ang) -> np.ndarray:
    """Rotation matrices (k, 3, 3) about one unit axis by angles ``ang`` (k,) (Rodrigues)."""
    k = axis / np.linalg.norm(axis)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    ang = np.atleast_1d(ang)[:, None, None]
    return np.eye(3) + np.sin(ang) * kx + (1 - np.cos(ang)) * (kx @ kx)


def section_centroid(mesh: trimesh.Trimesh, z: float) -> np.ndarray:
    """Area centroid of the mesh's section by the plane at height ``z`` (largest loop)."""
    sec = mesh.section(plane_origin=[0, 0, z], plane_normal=[0, 0, 1])
    if sec is None:
        raise ValueError(f"the humerus has no section at z = {z:.1f} mm")
    planar, to3d = sec.to_2D()
    polys = list(planar.polygons_full)
    if not polys:
        raise ValueError(f"the humerus section at z = {z:.1f} mm is not closed")
    p = max(polys, key=lambda q: q.area)
    c = np.array([*p.centroid.coords[0], 0.0, 1.0])
    return (to3d @ c)[:3]


# --------------------------------------------------------------------------------------
# Template
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Template:
    vertices: np.ndarray  # (n, 3) mm, local frame, origin = centre of the articular cap's sphere
    faces: np.ndarray
    normals: np.ndarray
    head_radius: float  # R0 [mm]
    neck_axis: np.ndarray  # n0, unit, towards the head
    cap_cos: float  # cos of the cap's half-angle (articular margin at n . u = cap_cos)
    cap: np.ndarray  # bool per vertex: the fitted articular cap
    gt_apex: np.ndarray  # (3,) apex of the greater tuberosity
    glenoid: trimesh.Trimesh  # closed glenoid region, local frame (mm)
    glenoid_centre: np.ndarray  # (3,) the model's Glenoid_Center marker
    clavicle: trimesh.Trimesh  # closed clavicle, local frame (mm)
    source: str  # the humerus file read


def _os_to_local(p) -> np.ndarray:
    """OpenSim (x anterior, y superior, z right; m) -> local (x lateral, y anterior, z superior; mm)."""
    p = np.asarray(p, float)
    return 1000.0 * p[..., [2, 0, 1]]


def articular_cap(v: np.ndarray, normals: np.ndarray, band_mm: float = 25.0, rounds: int = 6):
    """Sphere, axis, margin and mask of the articular cap (module doc)."""
    s = fit_sphere(v[v[:, 2] >= v[:, 2].max() - band_mm])
    c, r = s.centre, s.radius
    rel = v - c
    dist = np.linalg.norm(rel, axis=1)
    cap = np.abs(dist - r) < 2.0 * CAP_TOL_MM
    for _ in range(rounds):
        u = rel / dist[:, None]
        n = u[cap].mean(axis=0)
        n /= np.linalg.norm(n)
        cap = (np.abs(dist - r) < CAP_TOL_MM) & (np.einsum("ij,ij->i", normals, u) > 0.9) & (u @ n > np.cos(np.radians(80)))
        s = fit_sphere(v[cap])
        c, r = s.centre, s.radius
        rel = v - c
        dist = np.linalg.norm(rel, axis=1)
    u = rel / dist[:, None]
    n = u[cap].mean(axis=0)
    n /= np.linalg.norm(n)
    cap_cos = float(np.percentile(u[cap] @ n, 5))
    return c, float(r), n, cap_cos, cap


def _opensim_placements(model_path: Path) -> dict:
    """Scapula and clavicle body transforms and the Glenoid_Center marker, relative to the
    glenohumeral centre (the humerus body's origin) in the thorax frame, at the model's default pose."""
    from rtsa.msk.osim import load_model

    model, state = load_model(model_path)

    def transform(name):
        t = model.getBodySet().get(name).getTransformInGround(state)
        rot = np.array([[t.R().get(i, j) for j in range(3)] for i in range(3)])
        return rot, np.array([t.p().get(i) for i in range(3)])

    r_th, _ = transform("thorax")
    _, gh = transform("humerus")
    out = {}
    for body in ("scapula", "clavicle"):
        rot, p = transform(body)
        geom = model.getBodySet().get(body).get_attached_geometry(0)
        scale = np.array([geom.get_scale_factors().get(i) for i in range(3)])
        out[body] = (r_th.T @ rot, r_th.T @ (p - gh), scale)
    marker = model.getMarkerSet().get("Glenoid_Center")
    loc = marker.getLocationInGround(state)
    out["glenoid_centre"] = r_th.T @ (np.array([loc.get(i) for i in range(3)]) - gh)
    return out


def _placed(points, placement) -> np.ndarray:
    rot, p, scale = placement
    return _os_to_local((np.asarray(points) * scale) @ rot.T + p)


def check_model_files(model_dir, model_file) -> dict[str, Path]:
    """The model files the opensim anatomy reads; a missing one stops with the file and the switch."""
    d = Path(model_dir) if model_dir else None
    files = {"model": (d / model_file) if d else Path(str(model_file))}
    for name in ("humerus", "scapula", "clavicle"):
        files[name] = (d / "Geometry" / f"{name}.vtp") if d else Path(f"Geometry/{name}.vtp")
    for f in files.values():
        if not d or not f.is_file():
            raise InputDataError(f, "missing: demo.geometry.anatomy is 'opensim', which builds the demo bones from "
                                    "the OpenSim model in data.msk.model_dir; configure that directory or set "
                                    "demo.geometry.anatomy: analytic")
    return files


@functools.lru_cache(maxsize=2)
def load_template(model_dir: str, model_file: str) -> Template:
    """The template bones of the model (module doc); cached per model directory."""
    files = check_model_files(model_dir, model_file)
    hpd = read_vtp(files["humerus"])
    hum = merge_close(_os_to_local(hpd.points), hpd.triangles, 1.5)
    top = hum.vertices[:, 2].max()
    hum = cut_and_cap(hum, [0, 0, 1], [0, 0, top - TEMPLATE_LENGTH_MM])
    v, f = trimesh.remesh.subdivide_loop(hum.vertices, hum.faces, iterations=SUBDIVISIONS)
    mesh = trimesh.Trimesh(v, f, process=True)
    if not mesh.is_watertight:
        raise InputDataError(files["humerus"], "the humerus template could not be closed (not watertight)")
    c, r, n, cap_cos, cap = articular_cap(mesh.vertices, mesh.vertex_normals)
    v = mesh.vertices - c
    mesh = trimesh.Trimesh(v, mesh.faces, process=False)
    u = v / np.linalg.norm(v, axis=1)[:, None]
    w = cap_weight(v, u, n, cap_cos, r)
    lateral = (v[:, 0] > 0) & (w == 0)
    gt = v[lateral][np.argmax(v[lateral, 2])]
    place = _opensim_placements(files["model"])
    gc = _os_to_local(place["glenoid_centre"]) - c
    spd = read_vtp(files["scapula"])
    sv = _placed(spd.points, place["scapula"]) - c
    # glenoid region: near the marker, at most 14 mm medial of it (the glenoid neck)
    face_dir = -gc / np.linalg.norm(gc)  # from the glenoid towards the head centre (lateral)
    near = (np.linalg.norm(sv - gc, axis=1) < 24.0) & ((sv - gc) @ face_dir > -14.0)
    hull = ConvexHull(sv[near])
    glen = trimesh.Trimesh(sv[near], hull.simplices, process=True)
    trimesh.repair.fix_normals(glen)
    gv, gf = trimesh.remesh.subdivide_loop(glen.vertices, glen.faces, iterations=2)
    glen = trimesh.Trimesh(gv, gf, process=True)
    cpd = read_vtp(files["clavicle"])
    clav = merge_close(_placed(cpd.points, place["clavicle"]) - c, cpd.triangles, 1.0)
    cv, cf = trimesh.remesh.subdivide_loop(clav.vertices, clav.faces, iterations=1)
    clav = trimesh.Trimesh(cv, cf, process=True)
    return Template(np.asarray(mesh.vertices), np.asarray(mesh.faces), np.asarray(mesh.vertex_normals), r, n,
                    cap_cos, cap, gt, glen, gc, clav, str(files["humerus"]))


def cap_weight(v, u, n, cap_cos, r) -> np.ndarray:
    """Weight of the head-cap deformation per vertex: 1 on the cap, smooth to 0 over
    CAP_BLEND_DEG beyond its margin and between 1.15 and 1.5 R from the centre."""
    ang = np.degrees(np.arccos(np.clip(u @ n, -1, 1)))
    half = np.degrees(np.arccos(cap_cos))
    w_ang = 1.0 - _smoothstep((ang - half) / CAP_BLEND_DEG)
    dist = np.linalg.norm(v, axis=1)
    w_rad = 1.0 - _smoothstep((dist / r - 1.15) / 0.35)
    return w_ang * w_rad


# --------------------------------------------------------------------------------------
# One humerus
# --------------------------------------------------------------------------------------


@dataclass
class MeshHumerus(HumeralAxis):
    """A demo humerus from the template (local frame, mm; origin = true head centre)."""

    mesh: trimesh.Trimesh  # watertight, cut at z_crop and capped
    full: trimesh.Trimesh  # the deformed template (longer than the CT), for the CT's sections
    head_centre: np.ndarray
    head_radius: float  # the true sphere's radius
    neck_normal: np.ndarray  # true neck axis (towards the head)
    cap_cos: float  # articular margin: n . u = cap_cos on the true sphere
    distal_point: np.ndarray  # centroid of the shaft section 15 mm above the crop
    z_crop: float
    params: dict
    cap_w: np.ndarray | None = None  # weight of the head-cap deformation per vertex of ``full`` (1 on the cap, 0 off it)


def neck_angles(n, axis) -> tuple[float, float]:
    """(neck-shaft angle, retroversion) [deg] of neck axis ``n`` about humeral axis ``axis`` (module doc)."""
    a = axis / np.linalg.norm(axis)
    nsa = float(np.degrees(np.arccos(np.clip(n @ a, -1, 1))))
    med = np.array([-1.0, 0, 0]) - (np.array([-1.0, 0, 0]) @ a) * a
    med /= np.linalg.norm(med)
    post = np.cross(a, med)
    if post @ np.array([0, -1.0, 0]) < 0:
        post = -post
    perp = n - (n @ a) * a
    return nsa, float(np.degrees(np.arctan2(perp @ post, perp @ med)))


def _neck_direction(nsa, retro, axis) -> np.ndarray:
    a = axis / np.linalg.norm(axis)
    med = np.array([-1.0, 0, 0]) - (np.array([-1.0, 0, 0]) @ a) * a
    med /= np.linalg.norm(med)
    post = np.cross(a, med)
    if post @ np.array([0, -1.0, 0]) < 0:
        post = -post
    t, p = np.radians(nsa), np.radians(retro)
    return np.cos(t) * a + np.sin(t) * (np.cos(p) * med + np.sin(p) * post)


def tuberosity_gap(v, w_cap, radius) -> float:
    """Height of the head's apex (z = R) above the highest lateral bone off the cap [mm]."""
    sel = (v[:, 0] > 0) & (w_cap == 0)
    return float(radius - v[sel, 2].max())


def deform(t: Template, *, scale: float, head_radius: float, neck_shaft_angle: float, retroversion: float,
           tuberosity_gap_mm: float, ct_length_mm: float, spherical_cap: bool = False) -> MeshHumerus:
    """The template deformed to the requested size and head (module doc), cut for the CT; with
    ``spherical_cap`` the articular cap is moved radially onto the true sphere (weight ``w``)."""
    v = t.vertices * scale
    r_s = t.head_radius * scale
    z_crop = head_radius - ct_length_mm
    base = trimesh.Trimesh(v, t.faces, process=False)
    distal = section_centroid(base, z_crop + 15.0)
    axis = distal / np.linalg.norm(distal)
    n_new = _neck_direction(neck_shaft_angle, retroversion, axis)
    dist = np.linalg.norm(v, axis=1)
    u = v / dist[:, None]
    w = cap_weight(v, u, t.neck_axis, t.cap_cos, r_s)
    rot_axis = np.cross(t.neck_axis, n_new)
    ang = float(np.arctan2(np.linalg.norm(rot_axis), t.neck_axis @ n_new))
    moving = w > 0
    if np.linalg.norm(rot_axis) > 1e-12:
        rots = _rot(rot_axis, w[moving] * ang)
        v = v.copy()
        v[moving] = np.einsum("kij,kj->ki", rots, v[moving])
    v = v * (1.0 + w * (head_radius / r_s - 1.0))[:, None]
    if spherical_cap:  # the template's cap onto the sphere it was fitted with (module doc)
        d = np.linalg.norm(v, axis=1)
        v = v * (1.0 + w * (head_radius / d - 1.0))[:, None]
    # greater tuberosity: raise (or lower) a smooth bump to the requested gap below the apex
    gt = t.gt_apex * scale
    w_gt = np.exp(-np.sum((v - gt) ** 2, axis=1) / (2 * (GT_SIGMA * head_radius) ** 2)) * (w == 0)
    sel = (v[:, 0] > 0) & (w == 0)
    target = head_radius - tuberosity_gap_mm

    def top(d):
        return float((v[sel, 2] + d * w_gt[sel]).max())

    lo, hi = -40.0, 40.0
    for _ in range(50):  # top(d) increases with d
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if top(mid) < target else (lo, mid)
    delta = 0.5 * (lo + hi)
    v = v.copy()
    v[:, 2] += delta * w_gt
    full = trimesh.Trimesh(v, t.faces, process=False)
    mesh = cut_and_cap(full, [0, 0, 1], [0, 0, z_crop])
    distal = section_centroid(full, z_crop + 15.0)
    nsa, retro = neck_angles(n_new, distal / np.linalg.norm(distal))
    params = {"head_radius_mm": head_radius, "neck_shaft_angle_deg": nsa, "retroversion_deg": retro,
              "size_scale": scale, "tuberosity_gap_mm": tuberosity_gap(v, w, head_radius),
              "tuberosity_raise_mm": delta}
    return MeshHumerus(mesh, full, np.zeros(3), head_radius, n_new, t.cap_cos, distal, z_crop, params, w)


def make_humerus(rng: np.random.Generator, cfg: Mapping, t: Template) -> MeshHumerus:
    """Draw one shoulder's anatomy (config ranges) and deform the template."""
    scale = rng.uniform(*cfg["size_scale"])
    radius = rng.uniform(*cfg["head_radius_mm"])
    nsa = rng.uniform(*cfg["neck_shaft_angle_deg"])
    retro = rng.uniform(*cfg["retroversion_deg"])
    gap = rng.uniform(*cfg["tuberosity_gap_mm"])
    return deform(t, scale=scale, head_radius=radius, neck_shaft_angle=nsa, retroversion=retro,
                  tuberosity_gap_mm=gap, ct_length_mm=float(cfg["ct_length_mm"]),
                  spherical_cap=bool(cfg["spherical_cap"]))


def resected(hum: MeshHumerus, offset_mm: float, normal=None) -> trimesh.Trimesh:
    """The humerus with the head removed by the plane n . p = offset_mm (keep n . p <= offset);
    n: ``normal`` (unit), default the true neck axis."""
    n = hum.neck_normal if normal is None else np.asarray(normal, float) / np.linalg.norm(normal)
    return cut_and_cap(hum.mesh, -n, n * offset_mm)


def cut_normal(hum: MeshHumerus, inclination_deg: float, version_deg: float) -> np.ndarray:
    """The surgeon's cut normal: the true neck axis turned by ``inclination_deg`` in the plane of the
    neck and humeral axes (+ = away from the distal humeral axis: the cut's neck-shaft angle larger)
    and then by ``version_deg`` about the humeral axis (+ = more retroversion, as :func:`neck_angles`)."""
    a = hum.axis / np.linalg.norm(hum.axis)
    n = hum.neck_normal
    k = np.cross(a, n)
    n1 = _rot(k / np.linalg.norm(k), np.radians(inclination_deg))[0] @ n  # about a x n: away from a
    med = np.array([-1.0, 0, 0]) - (np.array([-1.0, 0, 0]) @ a) * a
    sign = 1.0 if np.cross(a, med) @ np.array([0, -1.0, 0]) >= 0 else -1.0  # posterior = sign * a x medial
    n2 = _rot(sign * a, np.radians(version_deg))[0] @ n1
    return n2 / np.linalg.norm(n2)


def place_glenoid(t: Template, hum: MeshHumerus, gap_mm: float, scale: float) -> trimesh.Trimesh:
    """The glenoid scaled about its centre by ``scale`` and moved along the line from the head
    centre to the glenoid so that its closest point lies ``gap_mm`` from the humerus surface."""
    c = t.glenoid_centre
    u = c / np.linalg.norm(c)
    g = (t.glenoid.vertices - c) * scale + c
    tree = cKDTree(hum.mesh.vertices)
    s = 0.0
    for _ in range(4):  # distances are nearly linear in the shift
        d, _ = tree.query(g + s * u)
        s += gap_mm - float(d.min())
    return trimesh.Trimesh(g + s * u, t.glenoid.faces, process=False)


def place_clavicle(t: Template, scale: float, depth_mm: float) -> trimesh.Trimesh:
    """The clavicle scaled about the glenohumeral centre and moved in depth (y) so that the
    centroid of its lateral half lies ``depth_mm`` anterior of the head centre."""
    v = t.clavicle.vertices * scale
    lat = v[:, 0] > np.median(v[:, 0])
    v = v + np.array([0.0, depth_mm - v[lat, 1].mean(), 0.0])
    return trimesh.Trimesh(v, t.clavicle.faces, process=False)


# --------------------------------------------------------------------------------------
# CT from a mesh: partial volume by sections and supersampled rows
# --------------------------------------------------------------------------------------


def _ranges(start: np.ndarray, count: np.ndarray) -> np.ndarray:
    """Concatenation of arange(start[i], start[i] + count[i]) over i."""
    total = int(count.sum())
    first = np.cumsum(count) - count
    return np.repeat(start - first, count) + np.arange(total)


def section_segments(vertices, faces, zs) -> tuple[np.ndarray, np.ndarray]:
    """Segments (k, 2, 2) in (x, y) of the mesh's sections by the planes z = zs, and the
    index of each segment's plane (k,)."""
    tri = vertices[faces]  # (f, 3, 3)
    tz = tri[:, :, 2]
    zmin, zmax = tz.min(1), tz.max(1)
    lo = np.searchsorted(zs, zmin, side="left")
    hi = np.searchsorted(zs, zmax, side="left")  # planes with zmin <= z < zmax
    count = hi - lo
    fidx = np.repeat(np.arange(len(faces)), count)
    pidx = _ranges(lo, count)
    z = zs[pidx]
    t3 = tri[fidx]
    pts = []
    for a, b in ((0, 1), (1, 2), (2, 0)):
        za, zb = t3[:, a, 2], t3[:, b, 2]
        cross = (za <= z) != (zb <= z)
        s = np.where(cross, (z - za) / np.where(zb != za, zb - za, 1.0), np.nan)
        p = t3[:, a, :2] + s[:, None] * (t3[:, b, :2] - t3[:, a, :2])
        pts.append(p)
    pts = np.stack(pts, 1)  # (k, 3, 2), exactly two finite
    ok = np.isfinite(pts[:, :, 0])
    keep = ok.sum(1) == 2
    pts, ok, pidx = pts[keep], ok[keep], pidx[keep]
    # the two finite crossings in edge order (= np.argsort(~ok, axis=1, kind="stable")[:, :2]):
    # the edges other than the one without a crossing
    missing = np.argmin(ok, axis=1)
    rows = np.arange(len(pts))
    seg = np.stack([pts[rows, np.where(missing == 0, 1, 0)], pts[rows, np.where(missing == 2, 1, 2)]], axis=1)
    return seg, pidx


def coverage(vertices, faces, xs, ys, zs, *, sub_z: int = 3, sub_y: int = 4) -> np.ndarray:
    """Fraction (z, y, x) of each voxel inside the closed mesh: voxel centres ``xs``, ``ys``,
    ``zs`` (regular), each voxel's slab sampled by ``sub_z`` planes, each plane's pixel rows
    by ``sub_y`` lines, the coverage along a line exact (even-odd rule on the section)."""
    px, py = xs[1] - xs[0], ys[1] - ys[0]
    dz = zs[1] - zs[0] if len(zs) > 1 else 1.0
    zoff = (np.arange(sub_z) + 0.5) / sub_z - 0.5
    planes = (zs[:, None] + zoff[None, :] * dz).ravel()  # sorted
    seg, pidx = section_segments(np.asarray(vertices, float), np.asarray(faces), planes)
    yoff = (np.arange(sub_y) + 0.5) / sub_y - 0.5
    lines = (ys[:, None] + yoff[None, :] * py).ravel()  # (ny * sub_y,)
    n_lines = len(lines)
    y0, y1 = seg[:, 0, 1], seg[:, 1, 1]
    lo = np.searchsorted(lines, np.minimum(y0, y1), side="left")
    hi = np.searchsorted(lines, np.maximum(y0, y1), side="left")
    cnt = hi - lo
    sidx = np.repeat(np.arange(len(seg)), cnt)
    lidx = _ranges(lo, cnt)
    s = seg[sidx]
    yl = lines[lidx]
    t = (yl - s[:, 0, 1]) / (s[:, 1, 1] - s[:, 0, 1])
    xc = s[:, 0, 0] + t * (s[:, 1, 0] - s[:, 0, 0])
    key = pidx[sidx] * n_lines + lidx  # one (plane, line) per key
    order = np.lexsort((xc, key))
    key, xc = key[order], xc[order]
    first = np.r_[0, np.flatnonzero(np.diff(key)) + 1]
    rank = np.arange(len(key)) - np.repeat(first, np.diff(np.r_[first, len(key)]))
    sign = np.where(rank % 2 == 0, 1.0, -1.0)
    nx = len(xs)
    fpos = (xc - (xs[0] - px / 2)) / px  # position in pixel units from the left edge
    k = np.floor(fpos).astype(int)
    frac = np.clip(k + 1 - fpos, 0.0, 1.0)
    k = np.clip(k, -1, nx)
    frac = np.where(k < 0, 1.0, frac)  # a crossing left of the grid covers the whole first pixel
    k = np.maximum(k, 0)
    # the cumulative sum is linear: accumulate the sub-planes and sub-lines of a voxel row first
    ny = len(ys)
    cell = (key // n_lines) // sub_z * ny + (key % n_lines) // sub_y
    size = len(zs) * ny * (nx + 2)
    flat = cell * (nx + 2) + k
    wgt = sign / (sub_z * sub_y)
    diff = (np.bincount(flat, wgt * frac, minlength=size)
            + np.bincount(flat + 1, wgt * (1.0 - frac), minlength=size)).reshape(len(zs), ny, nx + 2)
    cov = np.cumsum(diff, axis=2)[:, :, :nx]
    return np.clip(cov, 0.0, 1.0)


# --------------------------------------------------------------------------------------
# CT from the meshes: cortical shell, cancellous bone, glenoid, noise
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


def ct_volume(hum: MeshHumerus, glenoid, cfg: Mapping, rng: np.random.Generator):
    """HU volume (z, y_local, x_local) and its grid: the humerus's partial volume with a
    cortical shell (``ct_cortical_mm`` thick at ``ct_cortical_hu``) around cancellous bone
    (``ct_bone_hu``), the glenoid (``ct_bone_hu``), soft tissue 0 HU, noise ``ct_noise_hu``."""
    px, sl = float(cfg["ct_pixel_mm"]), float(cfg["ct_slice_mm"])
    b = hum.mesh.bounds
    gb = glenoid.bounds
    xs = np.arange(min(b[0, 0] - 4.0, gb[1, 0] - 6.0), b[1, 0] + 4.0, px)
    ys = np.arange(b[0, 1] - 4.0, b[1, 1] + 4.0, px)
    zs = np.arange(hum.z_crop + 0.5 * sl, hum.head_radius + 4.0, sl)  # first slice half a slice above the crop
    f_h = coverage(hum.full.vertices, hum.full.faces, xs, ys, zs)
    f_g = coverage(glenoid.vertices, glenoid.faces, xs, ys, zs)
    shell = near_background(f_h >= 0.5, float(cfg["ct_cortical_mm"]), (sl, px, px))
    bone = np.where(shell, float(cfg["ct_cortical_hu"]), float(cfg["ct_bone_hu"]))
    hu = f_h * bone + f_g * float(cfg["ct_bone_hu"]) + rng.normal(0.0, float(cfg["ct_noise_hu"]), f_h.shape)
    return hu, xs, ys, zs, px, sl


# --------------------------------------------------------------------------------------
# Silhouettes
# --------------------------------------------------------------------------------------


def silhouette_2d(points2d: np.ndarray, mesh: trimesh.Trimesh) -> shapely.Polygon:
    """Outline of the projection (``points2d``: the mesh's vertices projected) of a closed mesh:
    the union of its projected faces, found from the projected contour generator (edges between
    a front- and a back-facing face): the outer boundary of the regions it encloses."""
    tri = points2d[mesh.faces]
    area = ((tri[:, 1, 0] - tri[:, 0, 0]) * (tri[:, 2, 1] - tri[:, 0, 1])
            - (tri[:, 2, 0] - tri[:, 0, 0]) * (tri[:, 1, 1] - tri[:, 0, 1]))
    adj = mesh.face_adjacency
    sil = np.sign(area[adj[:, 0]]) != np.sign(area[adj[:, 1]])
    edges = mesh.face_adjacency_edges[sil]
    lines = shapely.multilinestrings(points2d[edges])
    noded = shapely.union_all(lines)
    polys = shapely.get_parts(shapely.polygonize(shapely.get_parts(noded)))
    shape = None
    if len(polys):
        shape = shapely.union_all(shapely.make_valid(polys))
        if shape.geom_type != "Polygon":
            parts = [g for g in shapely.get_parts(shape) if g.geom_type == "Polygon"]
            shape = max(parts, key=lambda g: g.area) if parts else None
    # the contour generator did not close (rounding at a crossing): the union of the faces
    used = np.flatnonzero(np.bincount(np.asarray(mesh.faces).ravel(), minlength=len(points2d)))  # = np.unique(faces)
    if shape is None or not shapely.contains_xy(shape.buffer(0.05), *points2d[used].T).all():
        front = tri[area > 0]
        shape = shapely.union_all(shapely.polygons(np.concatenate([front, front[:, :1]], axis=1)), grid_size=1e-4)
        if shape.geom_type != "Polygon":
            shape = max(shapely.get_parts(shape), key=lambda g: g.area)
    return shapely.Polygon(shape.exterior)
