"""The demo's two studies written from the seed (config ``demo``; workflow/rules/demo.smk).

Geometry study (:func:`generate_geometry`; thesis 4.2.1, 5.2; docs/geometry.md), under ``outdir``:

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

Magnification study (:func:`generate_magnification`; thesis 4.1, 5.1; docs/magnification.md):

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

Random streams (deterministic from ``demo.seed``): [seed, 1] the magnification study (cohort,
then per image its pose, date, laterality and clicks), [seed, 1, i] the pixels of image i;
[seed, 2] the geometry cohort, [seed, 2, k] shoulder k (the analytic anatomy's draws, and those
the opensim anatomy shares with it), [seed, 2, k, 1] the opensim anatomy's own (anatomy, films,
cut level), [seed, 2, k, 2] its head change and the cut's angles (:mod:`rtsa.demo.pathology`). Every function here names the order of its draws; changing it changes every demo file.
The parts: the cohorts (:mod:`rtsa.demo.cohort`), the anatomies
(:mod:`rtsa.demo.analytic_anatomy`, :mod:`rtsa.demo.opensim_anatomy`), the implant
(:mod:`rtsa.demo.implant`), the films (:mod:`rtsa.demo.films`), the clicks
(:mod:`rtsa.demo.clicks`) and the files (:mod:`rtsa.demo.writers`).
"""

from __future__ import annotations

import copy
import datetime as dt
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from rtsa.demo import analytic_anatomy, clicks, films, shoulder_film, writers
from rtsa.demo.cohort import draw_geometry_cohort, draw_magnification_cohort
from rtsa.demo.implant import HUMERAL_BODY_DIAMETER_MM, PostopHumerus, draw_implant
from rtsa.demo.pose import pose_matrix

if TYPE_CHECKING:
    from rtsa.demo.opensim_anatomy import Template

MAIN_OBSERVER = "main"
# the observers' clicks on the magnification films: spread over this stretch of the edges
# [px] about a point drawn within +-5 % of the middle of a grid of this size [px]: the earlier
# demo's 512 x 512 films (0.4 x 512), kept so that the clicks are the same numbers
CLICK_STRETCH_PX = 0.4 * 512
CLICK_GRID_PX = 512
UNREADABLE_REASONS = {"off_film": "implant off the film: the film's top edge cuts the humeral body a few mm above "
                                  "its distal end",
                      "motion_blur": "heavy motion blur: the patient moved by 8-14 mm during the exposure",
                      "dense_bone": "edges hidden behind dense bone, clipped by the window"}
NO_SPACING_REASON = "no pixel-spacing tags (PixelSpacing, ImagerPixelSpacing)"
TABLE_HEIGHT_MM = (-300, -200)  # the CT table: z of the head centre in LPS, drawn per shoulder


# --------------------------------------------------------------------------------------
# One shoulder of the geometry study
# --------------------------------------------------------------------------------------


def analytic_shoulder(row, cfg: Mapping, rng: np.random.Generator, outdir: Path, seed: int, mag_range) -> dict:
    """Write one shoulder's raw data (analytic anatomy); return its ground-truth record.

    The random draws come in a fixed order (humerus, CT noise and table height, poses,
    clavicle, resection, implant, image noise, clicks), so a shoulder's files depend on its
    own seed only."""
    sdir = outdir / "shoulders" / row.shoulder_id
    hum = analytic_anatomy.make_humerus(rng, cfg)
    hu, xs, ys, zs, px, sl = analytic_anatomy.ct_volume(hum, cfg, rng)
    head_lps = writers.write_ct(sdir / "ct", hu, xs, ys, zs, row, seed, px, sl, rng.uniform(*TABLE_HEIGHT_MM))
    poses = films.draw_poses(cfg, rng, row.side, mag_range)
    clav = analytic_anatomy.clavicle_shape(rng)
    noise = float(cfg["operator_noise_mm"][row.operator])
    sp = float(cfg["pixel_spacing_mm"])
    edge_noise = clicks.edge_click_sd_true_mm(cfg, poses.mpost)
    pre = films.Projection(row.side, poses.mpre, 0.0, poses.t_pre, sp)
    post = films.Projection(row.side, poses.mpost, poses.gamma_post, poses.t_post, sp)
    hum_pre = analytic_anatomy.silhouette(hum, pose_matrix(hum, poses.rot_pre, poses.abd_pre), np.zeros(2))
    hum_post = _analytic_postop(hum, row, poses, cfg, rng)
    imp = draw_implant(row, hum_post, edge_noise, cfg, rng)
    images = films.projection_images(int(cfg["rows"]), int(cfg["columns"]), pre, post, hum_pre, hum_post.outline,
                                     clav, imp.outlines(), rng)
    for name, img in zip(("preop", "postop"), images):
        writers.write_shoulder_film(sdir / f"{name}.dcm", img, row, seed, name, pixel_spacing_mm=pre.spacing,
                                    imager_pixel_spacing_mm=float(cfg["imager_pixel_spacing_mm"]))
    # the operator's clicks: noise in mm at the object; clicks in the image get (1+M) of it
    n_hum, n_clav = int(cfg["contour_points_humerus"]), int(cfg["contour_points_clavicle"])

    def seg(poly, n, proj):
        return proj.px(clicks.operator_points(poly, n, noise, rng))

    writers.write_segmentation(sdir / "preop.csv", [(0, seg(hum_pre, n_hum, pre)), (1, seg(clav, n_clav, pre))])
    writers.write_segmentation(sdir / "postop.csv", [
        (0, seg(hum_post.outline, n_hum, post)), (1, seg(clav, n_clav, post)),
        (2, post.px(imp.lat_e)), (3, post.px(imp.med_e)), (4, post.px(imp.sup_e)), (5, post.px(imp.inf_e)),
    ])
    return _truth(row, poses, hum_post, head_lps, noise, hum)


def _analytic_postop(hum: analytic_anatomy.Humerus, row, poses: films.Poses, cfg: Mapping,
                     rng: np.random.Generator) -> PostopHumerus:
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
    outline = analytic_anatomy.silhouette(resected, rot_m_post, head_centre_post)
    return PostopHumerus(cor_post, a_post, d_h, head_centre_post, h_res, outline)


def opensim_shoulder(row, cfg: Mapping, rng: np.random.Generator, xrng: np.random.Generator, outdir: Path, seed: int,
                     mag_range, template: Template, prng: np.random.Generator) -> dict:
    """Write one shoulder's raw data from the template (opensim anatomy); return its ground-truth record.

    ``rng`` draws what the analytic demo draws (CT noise, table height, poses, implant, image
    noise, clicks) in the same order; ``xrng`` (a separate stream) the anatomy, films, cut level;
    ``prng`` (a third) the head change of the indication, then the cut's two angles."""
    # here, not at the top: only the opensim anatomy's jobs import trimesh
    from rtsa.demo import opensim_anatomy, pathology

    sdir = outdir / "shoulders" / row.shoulder_id
    hum = opensim_anatomy.make_humerus(xrng, cfg, template)
    hum = pathology.changed_humerus(hum, pathology.draw_change(prng, row.indication, cfg["head_changes"]))
    scale = hum.params["size_scale"]
    gap = float(xrng.uniform(*cfg["glenoid_gap_mm"]))
    glenoid = opensim_anatomy.place_glenoid(template, hum, gap, scale)
    hu, xs, ys, zs, px, sl = opensim_anatomy.ct_volume(hum, glenoid, cfg, rng)
    head_lps = writers.write_ct(sdir / "ct", hu, xs, ys, zs, row, seed, px, sl, rng.uniform(*TABLE_HEIGHT_MM))
    poses = films.draw_poses(cfg, rng, row.side, mag_range)
    pre, post = films.draw_films(cfg, xrng, row.side, poses)
    depth_clav = float(xrng.uniform(*cfg["clavicle_depth_mm"]))
    clav = opensim_anatomy.place_clavicle(template, scale, depth_clav)
    noise = float(cfg["operator_noise_mm"][row.operator])

    # preoperative humerus: the posed mesh projected
    rot_pre = pose_matrix(hum, poses.rot_pre, poses.abd_pre)
    hum_pre = opensim_anatomy.silhouette_2d(pre.image_mm(hum.mesh.vertices @ rot_pre.T), hum.mesh)
    # postoperative: COR shifted by d_COR, head centre at COR + d_H, head cut at the anatomical neck
    cor_post = np.array([-row.true_cor_medial_mm, -row.true_cor_inferior_mm])
    b = np.radians(poses.abd_post)
    a_post = np.array([np.sin(b), -np.cos(b)])
    n_lat = np.array([np.cos(b), np.sin(b)])
    d_h = row.true_prolongation_axial_mm * a_post + row.true_prolongation_lateral_mm * n_lat
    head_post = cor_post + d_h
    # the surgeon's cut: its level along the neck axis below the articular margin, its normal the
    # neck axis turned by a few degrees (inclination, version); the cut plane n_cut . p = offset
    cut_depth = float(xrng.uniform(*cfg["neck_cut_depth_mm"]))
    incl, vers = (float(a) for a in prng.uniform(-1.0, 1.0, 2) * float(cfg["cut_angle_deg"]))
    n_cut = opensim_anatomy.cut_normal(hum, incl, vers)
    offset = float(n_cut @ (hum.neck_normal * (hum.head_radius * hum.cap_cos - cut_depth)))
    res_mesh = opensim_anatomy.resected(hum, offset, n_cut)
    rot_post = pose_matrix(hum, poses.rot_post, poses.abd_post)
    pts_post = res_mesh.vertices @ rot_post.T + np.array([head_post[0], 0.0, head_post[1]])
    hum_post = opensim_anatomy.silhouette_2d(post.image_mm(pts_post), res_mesh)
    post_h = PostopHumerus(cor_post, a_post, d_h, head_post, -offset, hum_post)
    imp = draw_implant(row, post_h, clicks.edge_click_sd_true_mm(cfg, poses.mpost), cfg, rng)

    # clavicle: the same bone on both films; each film shows it clipped to its exposed field,
    # the operator traces it on both films as far medially as both show it
    pre = films.collimate(pre, cfg, xrng, hum_pre)
    post = films.collimate(post, cfg, xrng, hum_post)
    clav_pre, cut_pre = films.exposed(pre, opensim_anatomy.silhouette_2d(pre.image_mm(clav.vertices), clav))
    clav_post, cut_post = films.exposed(post, opensim_anatomy.silhouette_2d(post.image_mm(clav.vertices), clav))
    traced, lat_cut = films.common_clavicle(clav, pre, post)
    trace_pre = opensim_anatomy.silhouette_2d(pre.image_mm(traced.vertices), traced)
    trace_post = opensim_anatomy.silhouette_2d(post.image_mm(traced.vertices), traced)

    images = films.film_images(int(cfg["rows"]), int(cfg["columns"]), pre, post, hum_pre, hum_post, clav_pre,
                               clav_post, imp.outlines(), rng)
    for name, img, film in zip(("preop", "postop"), images, (pre, post)):
        writers.write_shoulder_film(
            sdir / f"{name}.dcm", img, row, seed, name, pixel_spacing_mm=film.spacing,
            imager_pixel_spacing_mm=float(cfg["imager_pixel_spacing_mm"]),
            source_distances_mm=(film.sid, film.sod) if film.projection == "point_source" else None)
    shape = float(cfg["click_spacing_shape"])
    n_hum, n_clav = int(cfg["contour_points_humerus"]), int(cfg["contour_points_clavicle"])

    def seg(poly, n, film):
        return film.to_px(clicks.operator_trace(poly, n, noise * (1 + film.mag / 100.0), shape, rng))

    writers.write_segmentation(sdir / "preop.csv", [(0, seg(hum_pre, n_hum, pre)), (1, seg(trace_pre, n_clav, pre))])
    writers.write_segmentation(sdir / "postop.csv", [
        (0, seg(hum_post, n_hum, post)), (1, seg(trace_post, n_clav, post)),
        (2, post.px(imp.lat_e)), (3, post.px(imp.med_e)), (4, post.px(imp.sup_e)), (5, post.px(imp.inf_e)),
    ])
    truth = _truth(row, poses, post_h, head_lps, noise, hum)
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
        "cut_below_centre_mm": -offset, "cut_inclination_deg": incl, "cut_version_deg": vers,
        "cut_normal_x": n_cut[0], "cut_normal_y": n_cut[1], "cut_normal_z": n_cut[2],
        "cut_neck_shaft_angle_deg": opensim_anatomy.neck_angles(n_cut, hum.axis)[0],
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


def _truth(row, poses: films.Poses, post: PostopHumerus, head_lps: np.ndarray, noise: float, hum) -> dict:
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


# --------------------------------------------------------------------------------------
# The geometry study
# --------------------------------------------------------------------------------------


def generate_geometry(cfg: Mapping, seed: int, outdir: str | Path, magnification_range_pct=None, *, model_dir=None,
                      model_file=None) -> dict[str, Path]:
    """Write the whole demo geometry cohort; return the paths written.

    ``magnification_range_pct`` (min, max) bounds the drawn magnifications (the magnification
    study's observed range, so that the analysis's scan can find them); default from config.
    ``model_dir`` / ``model_file`` (config data.msk) hold the OpenSim bones that the ``opensim``
    anatomy reads (:mod:`rtsa.demo.opensim_anatomy`); the ``analytic`` anatomy needs neither.
    """
    outdir = Path(outdir)
    anatomy_kind = cfg["anatomy"]
    if anatomy_kind not in ("analytic", "opensim"):
        raise ValueError(f"demo.geometry.anatomy must be analytic or opensim, got {anatomy_kind!r}")
    if anatomy_kind == "analytic" and cfg["projection"] != "orthographic":
        raise ValueError("demo.geometry.projection: point_source needs demo.geometry.anatomy: opensim")
    template = None
    if anatomy_kind == "opensim":
        from rtsa.demo.opensim_anatomy import load_template

        template = load_template(str(model_dir or ""), str(model_file or ""))
    rng = np.random.default_rng([seed, 2])  # stream 2: geometry cohort
    cohort = draw_geometry_cohort(cfg, rng)
    mag_range = tuple(magnification_range_pct or cfg["magnification_range_pct"])
    truths, sheet = [], []
    only = set(cfg.get("only_shoulders") or [])
    for row in cohort.itertuples(index=False):
        srng = np.random.default_rng([seed, 2, int(row.shoulder_id[1:])])
        if only and row.shoulder_id not in only:
            continue
        if template is None:
            truths.append(analytic_shoulder(row, cfg, srng, outdir, seed, mag_range))
        else:
            xrng = np.random.default_rng([seed, 2, int(row.shoulder_id[1:]), 1])  # anatomy, films, cut level
            prng = np.random.default_rng([seed, 2, int(row.shoulder_id[1:]), 2])  # head change, cut angles
            truths.append(opensim_shoulder(row, cfg, srng, xrng, outdir, seed, mag_range, template, prng))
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
    sheet_path = writers.write_sheet(sheet, outdir / "shoulders.tsv")
    truth_path = writers.write_truth(truths, outdir / "ground_truth.tsv")
    return {"sheet": sheet_path, "ground_truth": truth_path, "shoulders": outdir / "shoulders"}


# --------------------------------------------------------------------------------------
# The magnification study
# --------------------------------------------------------------------------------------


def generate_magnification(cfg: Mapping, seed: int, outdir: str | Path, *, edge_click_sd_mm: float) -> dict[str, Path]:
    """Write the whole demo magnification study; return the paths written. ``edge_click_sd_mm``:
    SD of a click perpendicular to the edge, image mm (config demo.geometry.edge_click_sd_mm,
    the same operators' clicks as the geometry demo's implant edges).

    The films (:mod:`rtsa.demo.shoulder_film`) are whole radiographs of ``rows`` x ``columns``
    pixels; their conditions come from stream [seed, 3] (:func:`rtsa.demo.shoulder_film.assign_conditions`).
    The observers click over :data:`CLICK_STRETCH_PX` about a point drawn as on the earlier demo's
    512-pixel films (:data:`CLICK_GRID_PX`), and each film puts the body under it, moved by whole
    pixels: the clicks are those numbers shifted, and every manual reading is the earlier demo's
    but on the off-film film (its clicks lie on the body's short visible stretch).
    ``only_images`` (config) writes those images only; the cohort, the conditions and the clicks
    are those of the whole study."""
    outdir = Path(outdir)
    rng = np.random.default_rng([seed, 1])  # stream 1: magnification study
    cohort = draw_magnification_cohort(cfg, rng)
    rows, cols = int(cfg["rows"]), int(cfg["columns"])
    ps, ips = float(cfg["pixel_spacing_mm"]), float(cfg["imager_pixel_spacing_mm"])
    observers = [f"ind{k + 1}" for k in range(int(cfg["n_independent_observers"]))]
    if not edge_click_sd_mm >= 0:
        raise ValueError(f"demo.geometry.edge_click_sd_mm must be >= 0, got {edge_click_sd_mm!r}")
    noise = float(edge_click_sd_mm) / ps  # image mm -> pixels of these images
    included_ids = cohort.loc[cohort.status == "included", "image_id"].to_numpy()
    k = min(int(cfg["n_independent_images"]), len(included_ids))
    independent = set(rng.choice(included_ids, k, replace=False))
    only = set(cfg.get("only_images") or [])
    unknown = only - set(cohort.image_id)
    if unknown:
        raise ValueError(f"demo.magnification.only_images: no such image(s) {sorted(unknown)}")

    # the films' conditions (stream 3); the off-film film is chosen by its tilt, the first pose draw
    # of each image in stream 1, which a copy of the stream replays ahead of the loop
    tilts = _tilts(copy.deepcopy(rng), cohort, independent, len(observers), noise)
    conditions = shoulder_film.assign_conditions(
        cfg["films"], np.random.default_rng([seed, 3]), list(cohort.image_id), list(cohort.status == "included"),
        independent, tilts)

    dicom_dir, ann_dir = outdir / "dicom", outdir / "annotations"
    truth_rows, sheet_rows = [], []
    base_date = dt.date(2014, 1, 1)
    for i, row in enumerate(cohort.itertuples(index=False)):
        width_px = (1 + row.true_magnification_pct / 100.0) * HUMERAL_BODY_DIAMETER_MM / ps
        if width_px > 0.85 * min(rows, cols):
            raise ValueError("demo.magnification: image too small for the implant; raise rows/columns")
        angle = np.radians(rng.uniform(-20, 20))
        centre = (CLICK_GRID_PX / 2 + rng.uniform(-0.05, 0.05) * CLICK_GRID_PX,
                  CLICK_GRID_PX / 2 + rng.uniform(-0.05, 0.05) * CLICK_GRID_PX)
        study_date = base_date + dt.timedelta(days=int(rng.integers(0, 4 * 365)))
        laterality = str(rng.choice(["L", "R"]))
        write = not only or row.image_id in only
        missing = row.status == "missing_spacing"
        fname = f"{row.image_id}.dcm"
        cond = conditions[i]
        stretch, film = CLICK_STRETCH_PX, None
        if write:
            # each film's pixels from its own stream: the cohort and the clicks do not depend on
            # how the film is drawn
            film = shoulder_film.render_film(
                np.random.default_rng([seed, 1, i]), rows=rows, cols=cols, spacing_mm=ps, imager_spacing_mm=ips,
                magnification_pct=row.true_magnification_pct, angle_rad=angle, click_centre=centre,
                click_stretch_px=CLICK_STRETCH_PX, side=laterality, bmi=row.weight_kg / (row.height_cm / 100) ** 2,
                conditions=cond, films_cfg=cfg["films"], implant_cfg=cfg["implant"])
            writers.write_study_radiograph(dicom_dir / fname, film.stored, row, seed, study_date=study_date,
                                           pixel_spacing_mm=None if missing else ps,
                                           imager_pixel_spacing_mm=None if missing else ips, laterality=laterality,
                                           photometric=film.photometric, encoding=cond.encoding)
            centre, stretch = film.click_centre, film.click_stretch_px
        readers = [MAIN_OBSERVER] + (observers if row.image_id in independent else [])
        for obs in readers:
            lat, med = clicks.click_edges(rng, width_px, angle, centre, stretch, noise)
            if write:
                writers.write_observer_clicks(ann_dir, row.image_id, obs, lat, med)
        if not write:
            continue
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
        unreadable = UNREADABLE_REASONS.get(cond.unreadable, "") or (NO_SPACING_REASON if missing else "")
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
                "readable": not unreadable,
                "unreadable_kind": cond.unreadable or ("no_spacing" if missing else ""),
                "unreadable_reason": unreadable,
                "photometric": cond.photometric,
                "dose_quanta": cond.dose,
                "overlap": cond.overlap,
                "enhancement": cond.enhancement,
                "field": cond.field,
                "encoding": cond.encoding,
                "laterality": laterality,
                **film.truth,
            }
        )
    sheet = writers.write_sheet(sheet_rows, outdir / "radiographs.tsv")
    truth = writers.write_truth(truth_rows, outdir / "ground_truth.tsv")
    return {"sheet": sheet, "dicom": dicom_dir, "annotations": ann_dir, "ground_truth": truth}


def _tilts(rng: np.random.Generator, cohort, independent, n_observers: int, noise_px: float) -> list[float]:
    """Each image's axis angle [deg]: the draws of :func:`generate_magnification`'s loop on a copy
    of its stream (the pose, date, laterality and every reader's clicks, in that order)."""
    tilts = []
    for row in cohort.itertuples(index=False):
        tilts.append(float(rng.uniform(-20, 20)))
        rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), rng.integers(0, 4 * 365), rng.choice(["L", "R"])
        for _ in range(1 + (n_observers if row.image_id in independent else 0)):
            clicks.click_edges(rng, 300.0, 0.0, (0.0, 0.0), CLICK_STRETCH_PX, noise_px)
    return tilts
