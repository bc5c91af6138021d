"""Parallax between the clavicle plane and the joint plane of point-source films (beyond the
thesis; docs/geometry.md "Parallax correction").

The thesis's method treats a radiograph as an orthographic projection with one magnification:
the clavicle, which lies anterior of the glenohumeral joint (towards the source of an AP film),
is assumed to be magnified like the joint. With a point source it is magnified more, and - what
matters for the clavicle fit that brings the postoperative film into the preoperative one - its
image is displaced relative to the joint's by an amount that grows with the joint's distance from
the central ray. Two films centred differently on the joint therefore show the clavicle displaced
differently, and the clavicle fit carries that difference into d_COR and d_H.

Geometry (AP film; the central ray hits the detector centre ``c``, image mm; the film's
source-image distance SID; the source-joint distance SOD): a point at lateral offset ``p`` from
the central ray and at depth ``d`` anterior of the joint projects to ``c + SID / (SOD - d) p``, a
point at the joint's depth to ``c + SID / SOD p``. A clavicle point traced at ``x`` would
therefore appear, were it at the joint's depth, at

    c + (SOD - d) / SOD (x - c)                                        (scale about c)

which is :func:`to_joint_plane`. Per film:

* SID is DistanceSourceToDetector (0018,1110), "distance in mm from source to detector center"
  (DICOM PS3.3, the same in the DX, CR and XA/XRF modules); a film without it is an input error
  (:func:`film_geometry`) when the correction is switched on.
* SOD = SID / (1 + M/100), M the film's magnification of the joint *as the method fits it*: the
  preoperative humerus fit's M_pre, the postoperative fit's M_post (from M_pre and the clavicle
  ratio, ``geometry.postop_magnification: clavicle``). DistanceSourceToPatient (0018,1111) is
  not used: in the DX Positioning Module it is the distance to the patient support / detector side
  nearest the patient (in the XA/XRF modules to the isocentre or centre of the field of view), not
  to the joint, so its meaning depends on the device and the module (docs/geometry.md).
* ``d`` is a population value (config ``geometry.parallax.clavicle_depth_mm``), the same for
  every film and shoulder: a patient's clavicle depth is not measurable on an AP film.
* ``c`` is the detector centre: (Columns / 2, Rows / 2) pixels in the image-mm frame of the
  segmentation (x = column x spacing, y = - row x spacing); the device is assumed to centre the
  central ray on the detector (no DX tag records otherwise).

Because SOD depends on the fitted magnification and the fitted magnification (through the
clavicle ratio) on the corrected clavicle, the correction is applied once the magnifications are
known: :func:`measure_with_parallax` runs the method on the traced contours (first pass), maps
both films' clavicle contours to the joint plane with the first pass's M_pre and M_post, and runs
the whole method again on the corrected contours (one refit, no further iteration). The refit
changes M by a fraction of a percent, which changes the factor (SOD - d) / SOD by about
``d dM / SID`` (~1e-4; the result's ``parallax.factor_residual`` records it per film), so a second
iteration would move the clavicle points by hundredths of a millimetre. The humerus contours and
the implant edges lie at the joint's depth and are left as traced.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rtsa.errors import InputDataError
from rtsa.io import distance_source_to_detector, open_dicom

SID_TAG = "DistanceSourceToDetector (0018,1110)"


@dataclass(frozen=True)
class FilmGeometry:
    """What the correction needs of one film: its file, SID and the central ray on the image."""

    path: str
    sid_mm: float
    centre_mm: tuple[float, float]  # detector centre in the segmentation's image mm (x right, y up)


def film_geometry(dicom_path, spacing_mm) -> FilmGeometry:
    """SID and detector centre of a film (``spacing_mm``: the (row, column) spacing the
    segmentation was scaled with). A film without DistanceSourceToDetector is an
    :class:`InputDataError` naming the file and the tag."""
    ds = open_dicom(dicom_path)
    sid = distance_source_to_detector(dicom_path, ds)
    if sid is None:
        raise InputDataError(dicom_path, f"missing DICOM tag {SID_TAG}: the parallax correction "
                                         "(geometry.parallax.correct: true) needs the film's source-image "
                                         "distance; set geometry.parallax.correct: false to measure this "
                                         "cohort without the correction (the thesis's method)")
    rows, columns = int(ds.Rows), int(ds.Columns)
    return FilmGeometry(str(dicom_path), float(sid),
                        (columns / 2.0 * float(spacing_mm[1]), -rows / 2.0 * float(spacing_mm[0])))


def source_joint_distance(sid_mm: float, magnification_pct: float) -> float:
    """SOD of the joint from the film's SID and the joint's magnification M [%]: SID / (1 + M/100)."""
    return float(sid_mm) / (1.0 + float(magnification_pct) / 100.0)


def joint_plane_factor(sod_mm: float, depth_mm: float) -> float:
    """(SOD - d) / SOD: the scale about the central ray that maps a point at depth ``d`` anterior
    of the joint to where it would appear at the joint's depth."""
    if not sod_mm > depth_mm:
        raise ValueError(f"the clavicle depth {depth_mm} mm must be smaller than the source-joint distance {sod_mm} mm")
    return (float(sod_mm) - float(depth_mm)) / float(sod_mm)


def to_joint_plane(points, centre_mm, sod_mm: float, depth_mm: float) -> np.ndarray:
    """Image points (n x 2, mm) of structures ``depth_mm`` anterior of the joint -> where they
    would appear at the joint's depth: scaled about the central ray ``centre_mm`` by (SOD - d)/SOD."""
    c = np.asarray(centre_mm, float)
    return c + joint_plane_factor(sod_mm, depth_mm) * (np.asarray(points, float) - c)


def correct_clavicle(rad, film: FilmGeometry, magnification_pct: float, depth_mm: float):
    """The radiograph's segmentation with its clavicle contour mapped to the joint plane; and the
    record of the correction (SID, M, SOD, factor)."""
    sod = source_joint_distance(film.sid_mm, magnification_pct)
    out = dataclasses.replace(rad, clavicle=to_joint_plane(rad.clavicle, film.centre_mm, sod, depth_mm))
    return out, {"file": film.path, "sid_mm": film.sid_mm, "centre_mm": list(film.centre_mm),
                 "magnification_pct": float(magnification_pct), "sod_mm": sod,
                 "factor": joint_plane_factor(sod, depth_mm)}


def _summary(res: dict) -> dict:
    """What the result of the first pass keeps (the uncorrected measurement)."""
    return {"results": res["results"], "converged": res["converged"], "not_converged": res["not_converged"],
            "magnification_preop_pct": res["preop_fit"]["magnification_pct"],
            "magnification_postop_pct": res["postop_fit"]["magnification_pct"],
            "clavicle_ratio": res["clavicle_fit"]["mutual_magnification"]}


def measure_with_parallax(mesh, preop, postop, films: dict, *, side: str, glenosphere: str, settings,
                          depth_mm: float, first: dict | None = None) -> dict:
    """The method with the parallax correction (module doc): a first pass on the traced contours
    (``first``: its result, when already made with the same inputs and settings), both clavicle
    contours mapped to the joint plane with the first pass's magnifications, one refit.
    ``films``: {"preop": FilmGeometry, "postop": FilmGeometry}.

    The returned result is the refit's, with ``parallax`` (depth, per film SID / M / SOD / factor,
    the residual of the one iteration, the first pass's outputs) and ``settings.parallax`` (so
    that a comparison of settings tells corrected from uncorrected results)."""
    from rtsa.geometry.shoulder import measure_shoulder

    if settings.virtual_surgery or postop is None:
        raise ValueError("the parallax correction needs two films (not the virtual surgery, which has one)")
    if first is None:
        first = measure_shoulder(mesh, preop, postop, side=side, glenosphere=glenosphere, settings=settings)
    m_pre = float(first["preop_fit"]["magnification_pct"])
    m_post = float(first["postop_fit"]["magnification_pct"])
    pre_c, rec_pre = correct_clavicle(preop, films["preop"], m_pre, depth_mm)
    post_c, rec_post = correct_clavicle(postop, films["postop"], m_post, depth_mm)
    res = measure_shoulder(mesh, pre_c, post_c, side=side, glenosphere=glenosphere, settings=settings)
    for rec, key in ((rec_pre, "preop_fit"), (rec_post, "postop_fit")):
        m_new = float(res[key]["magnification_pct"])
        rec["magnification_refit_pct"] = m_new
        rec["factor_residual"] = joint_plane_factor(source_joint_distance(rec["sid_mm"], m_new), depth_mm) - rec["factor"]
    res["parallax"] = {"applied": True, "clavicle_depth_mm": float(depth_mm), "iterations": 1,
                       "preop": rec_pre, "postop": rec_post, "first_pass": _summary(first)}
    res["settings"] = dict(res["settings"], parallax={"correct": True, "clavicle_depth_mm": float(depth_mm)})
    return res


def films_of(row: dict, root, inputs: dict) -> dict:
    """{"preop", "postop"}: :class:`FilmGeometry` of a sheet row's two radiographs (paths relative
    to ``root``), ``inputs`` the loaded :class:`~rtsa.geometry.shoulder.RadiographInput` per film."""
    root = Path(root)
    return {name: film_geometry(root / row[f"{name}_radiograph"], inputs[name].spacing_mm) for name in ("preop", "postop")}


def check_config(cfg: dict | None) -> dict | None:
    """The config's ``geometry.parallax`` block checked (None / correct false: no correction)."""
    if cfg is None or not cfg.get("correct"):
        return None
    d = float(cfg["clavicle_depth_mm"])
    if not np.isfinite(d) or d < 0:
        raise ValueError(f"geometry.parallax.clavicle_depth_mm must be a depth >= 0 mm, got {cfg['clavicle_depth_mm']!r}")
    return {"correct": True, "clavicle_depth_mm": d}


__all__ = ["FilmGeometry", "film_geometry", "source_joint_distance", "joint_plane_factor", "to_joint_plane",
           "correct_clavicle", "measure_with_parallax", "films_of", "check_config", "SID_TAG"]
