"""The demo's files, in the formats a clinic hands over (docs/data-formats.md), written through the
stages' public writers: DICOM radiographs (:func:`rtsa.io.dicom.write_radiograph`), CT series
(:func:`rtsa.io.ct.write_ct_series`), the magnification study's edge annotations
(:func:`rtsa.magnification.annotations.write_edge_annotation`); and the geometry study's Fiji
segmentations, the sheets and the ground-truth tables.

Nothing here draws a random number: the generator (:mod:`rtsa.demo.generate`) hands over every
value, so that the order of its draws is all in one place.
"""

from __future__ import annotations

import datetime as dt
from pathlib import Path

import numpy as np
import pandas as pd
import pydicom
from pydicom.uid import ExplicitVRLittleEndian, JPEGLosslessSV1, JPEGLSLossless, RLELossless

from rtsa.io.ct import write_ct_series
from rtsa.io.dicom import write_radiograph
from rtsa.magnification.annotations import write_edge_annotation

GEOMETRY_STUDY_DATE = dt.date(2016, 1, 1)  # every film of the geometry study


def write_ct(ct_dir: Path, hu, xs, ys, zs, row, seed: int, px: float, sl: float, table_z: float) -> np.ndarray:
    """Write a (z, y_local, x_local) HU volume on the local grid ``xs``, ``ys``, ``zs`` (mm) as the
    shoulder's CT series in patient LPS, the head centre at table height ``table_z``; return the
    head centre (the local origin) in LPS mm."""
    side = row.side
    # local -> patient LPS: x_LPS = -x_local (right arm) / +x_local (left), y_LPS = -y_local
    sx = -1.0 if side == "R" else 1.0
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


def write_shoulder_film(path: Path, pixels, row, seed: int, name: str, *, pixel_spacing_mm: float,
                        imager_pixel_spacing_mm: float, source_distances_mm=None) -> None:
    """One radiograph (``name`` preop or postop) of a geometry-study shoulder; a point-source
    film's (SID, SOD) ``source_distances_mm`` are added as DistanceSourceToDetector (0018,1110) and
    DistanceSourceToPatient (0018,1111)."""
    write_radiograph(path, pixels, patient_id=row.patient_id, sex=row.sex,
                     age_years=int(row.age_years), study_date=GEOMETRY_STUDY_DATE,
                     pixel_spacing_mm=pixel_spacing_mm, imager_pixel_spacing_mm=imager_pixel_spacing_mm,
                     laterality=row.side, uid_seed=f"{seed}/geometry/{row.shoulder_id}/{name}")
    if source_distances_mm is None:
        return
    sid, sod = source_distances_mm
    ds = pydicom.dcmread(path)
    ds.DistanceSourceToDetector = round(float(sid), 2)
    ds.DistanceSourceToPatient = round(float(sod), 2)
    ds.save_as(path, enforce_file_format=True)


def write_segmentation(path: Path, groups) -> None:
    """An operator's Fiji multi-point export (index, X, Y, Counter; 2 decimals) of a shoulder's
    film: ``groups`` = [(counter, points), ...] in file order (rtsa.geometry.segmentation)."""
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


# the magnification study's encodings (what PACS exports write; all lossless) -> transfer syntax
ENCODINGS = {"explicit": ExplicitVRLittleEndian, "rle": RLELossless, "jpeg_ls": JPEGLSLossless,
             "jpeg_lossless": JPEGLosslessSV1}
_GDCM_SYNTAX = {JPEGLSLossless: "JPEGLSLossless", JPEGLosslessSV1: "JPEGLosslessProcess14_1"}


def write_study_radiograph(path: Path, pixels, row, seed: int, *, study_date: dt.date, pixel_spacing_mm,
                           imager_pixel_spacing_mm, laterality: str, photometric: str = "MONOCHROME2",
                           encoding: str = "explicit") -> None:
    """One radiograph of the magnification study (spacings None: the tag left out): ``pixels`` are
    the stored values in the ``photometric`` interpretation, written in the transfer syntax of
    ``encoding`` (:data:`ENCODINGS`)."""
    write_radiograph(
        path,
        pixels,
        patient_id=row.patient_id,
        sex=row.sex,
        age_years=row.age,
        study_date=study_date,
        pixel_spacing_mm=pixel_spacing_mm,
        imager_pixel_spacing_mm=imager_pixel_spacing_mm,
        laterality=laterality,
        uid_seed=f"{seed}/magnification/{row.image_id}",
        photometric=photometric,
    )
    encode(path, encoding)


def encode(path: Path, encoding: str) -> None:
    """Re-encode an Explicit VR Little Endian file in place, losslessly: RLE with pydicom's
    encoder; JPEG-LS and JPEG lossless (process 14, selection value 1), for which pydicom 3 has no
    encoder in the pinned environment, with GDCM, whose codestream goes into the file's own
    dataset (GDCM's writer adds elements of its own, among them a study time of the moment and a
    pixel spacing of 1 where the file has none)."""
    if encoding not in ENCODINGS:
        raise ValueError(f"demo.magnification.films.encodings: unknown encoding {encoding!r} (one of {sorted(ENCODINGS)})")
    ts = ENCODINGS[encoding]
    if ts == ExplicitVRLittleEndian:
        return
    ds = pydicom.dcmread(path)
    if ts in _GDCM_SYNTAX:
        import gdcm

        tmp = path.with_name(path.name + ".gdcm")
        reader = gdcm.ImageReader()
        reader.SetFileName(str(path))
        if not reader.Read():
            raise OSError(f"{path}: GDCM cannot read the file to re-encode it")
        change = gdcm.ImageChangeTransferSyntax()
        change.SetTransferSyntax(gdcm.TransferSyntax(getattr(gdcm.TransferSyntax, _GDCM_SYNTAX[ts])))
        change.SetInput(reader.GetImage())
        if not change.Change():
            raise OSError(f"{path}: GDCM cannot encode it as {ts.name}")
        writer = gdcm.ImageWriter()
        writer.SetFileName(str(tmp))
        writer.SetFile(reader.GetFile())
        writer.SetImage(change.GetOutput())
        if not writer.Write():
            raise OSError(f"{tmp}: GDCM cannot write the file")
        encoded = pydicom.dcmread(tmp)
        tmp.unlink()
        if encoded.file_meta.TransferSyntaxUID != ts:
            raise OSError(f"{path}: GDCM wrote {encoded.file_meta.TransferSyntaxUID}, not {ts}")
        ds.PixelData = encoded.PixelData
        ds["PixelData"].VR = "OB"
        ds["PixelData"].is_undefined_length = True
        ds.file_meta.TransferSyntaxUID = ts
    else:
        ds.compress(ts, encoding_plugin="pydicom", generate_instance_uid=False)
    ds.save_as(path, enforce_file_format=True)


def write_observer_clicks(annotations_dir: Path, image_id: str, observer: str, lateral_px, medial_px) -> None:
    """An observer's edge clicks on one image: ``<annotations_dir>/<image_id>/<observer>.csv``."""
    write_edge_annotation(annotations_dir / image_id / f"{observer}.csv", lateral_px, medial_px)


def write_sheet(rows: list[dict], path: Path) -> Path:
    """A study's sheet (TSV, one row per image or shoulder)."""
    pd.DataFrame(rows).to_csv(path, sep="\t", index=False)
    return path


def write_truth(rows: list[dict], path: Path) -> Path:
    """A study's ground truth (TSV, 6 decimals); only validation rules and tests read it."""
    pd.DataFrame(rows).to_csv(path, sep="\t", index=False, float_format="%.6f")
    return path
