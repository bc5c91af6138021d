"""CT series (DICOM slices) and STL surface meshes.

A CT series is a folder of single-slice DICOM files (CT Image Storage). A folder may hold more
than one series, as PACS exports do (a scout, a second reconstruction): the series used is the
one named by ``series`` (the shoulder sheet's ``ct_series`` column: its SeriesInstanceUID or
SeriesDescription), else the axial series with the most slices; localizers (ImageType
LOCALIZER), single images and series that are not axial are skipped, each with a log line
(:func:`select_series`). Reading sorts the slices along the slice normal (from ImageOrientationPatient and ImagePositionPatient), checks
that they form one regular grid - same series, orientation, matrix and pixel spacing, equal
slice spacing with no missing slice - and returns the volume in Hounsfield units
(RescaleSlope/Intercept applied) with the affine from voxel indices to patient coordinates
(LPS, mm). Any violation raises :class:`rtsa.errors.InputDataError` naming the folder (or
file) and the problem.

An STL given in place of the CT series is read as it is (trimesh), and must be a non-empty,
watertight (closed, manifold) surface.
"""

from __future__ import annotations

import datetime as _dt
import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydicom.dataset import FileDataset, FileMetaDataset
from pydicom.uid import ExplicitVRLittleEndian, generate_uid

from rtsa.errors import InputDataError
from rtsa.io.dicom import EncodedFile, check_pixel_data, decode_pixels, open_dicom

CT_SOP_CLASS = "1.2.840.10008.5.1.4.1.1.2"
log = logging.getLogger(__name__)
AXIAL_MIN_COS = np.cos(np.radians(45.0))  # a series whose slice normal is within 45 deg of z is axial


@dataclass(frozen=True)
class CTVolume:
    path: str
    hu: np.ndarray  # (slices, rows, columns), float32
    affine: np.ndarray  # 4x4: (slice, row, column, 1) index -> LPS mm
    pixel_mm: tuple[float, float]  # (row, column) spacing
    slice_mm: float
    patient_id: str

    @property
    def spacing(self) -> tuple[float, float, float]:
        return (self.slice_mm, self.pixel_mm[0], self.pixel_mm[1])


def write_ct_series(folder, hu, *, origin, pixel_mm: float, slice_mm: float, patient_id: str, sex: str,
                    age_years: int, study_date=_dt.date(2015, 6, 1), uid_seed: str | None = None,
                    manufacturer: str = "SIEMENS", model: str = "SOMATOM Definition") -> Path:
    """Write ``hu`` (slices, rows, columns) as axial slices; rows along +y, columns along +x (LPS)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    hu = np.asarray(hu)

    def _uid(kind):
        return generate_uid(entropy_srcs=[uid_seed, kind]) if uid_seed is not None else generate_uid()

    study, series, frame = _uid("study"), _uid("series"), _uid("frame")
    stored = np.clip(np.round(hu + 1024.0), 0, 4095).astype(np.uint16)

    def per_slice(k):
        """The elements that differ between the slices (file meta: MediaStorageSOPInstanceUID)."""
        uid = _uid(f"slice{k}")
        z = float(origin[2]) + k * slice_mm
        return uid, {"SOPInstanceUID": uid, "InstanceNumber": k + 1,
                     "ImagePositionPatient": [float(origin[0]), float(origin[1]), round(z, 4)],
                     "SliceLocation": round(z, 4), "PixelData": stored[k].tobytes()}

    def dataset(path, uid, values):
        meta = FileMetaDataset()
        meta.MediaStorageSOPClassUID = CT_SOP_CLASS
        meta.MediaStorageSOPInstanceUID = uid
        meta.TransferSyntaxUID = ExplicitVRLittleEndian
        ds = FileDataset(str(path), {}, file_meta=meta, preamble=b"\0" * 128)
        ds.SOPClassUID = CT_SOP_CLASS
        ds.StudyInstanceUID, ds.SeriesInstanceUID, ds.FrameOfReferenceUID = study, series, frame
        ds.Modality = "CT"
        ds.Manufacturer, ds.ManufacturerModelName = manufacturer, model
        ds.StudyDate = ds.SeriesDate = study_date.strftime("%Y%m%d")
        ds.PatientID, ds.PatientName, ds.PatientSex = patient_id, f"Anonymous^{patient_id}", sex
        ds.PatientAge = f"{int(age_years):03d}Y"
        ds.BodyPartExamined = "SHOULDER"
        ds.SeriesNumber = 1
        ds.ImageOrientationPatient = [1, 0, 0, 0, 1, 0]
        ds.SliceThickness = slice_mm
        ds.PixelSpacing = [pixel_mm, pixel_mm]
        ds.Rows, ds.Columns = stored.shape[1], stored.shape[2]
        ds.SamplesPerPixel, ds.PhotometricInterpretation = 1, "MONOCHROME2"
        ds.BitsAllocated, ds.BitsStored, ds.HighBit, ds.PixelRepresentation = 16, 12, 11, 0
        ds.RescaleIntercept, ds.RescaleSlope, ds.RescaleType = -1024, 1, "HU"
        ds.WindowCenter, ds.WindowWidth = 400, 1800
        for keyword, value in values.items():
            setattr(ds, keyword, value)
        return ds

    # the first slice is encoded by pydicom; the others are its bytes with the per-slice
    # elements re-encoded (rtsa.io.dicom.EncodedFile: the same bytes, without pydicom's
    # per-file overhead)
    template = None
    for k in range(hu.shape[0]):
        path = folder / f"slice_{k + 1:03d}.dcm"
        uid, values = per_slice(k)
        if template is None:
            template = EncodedFile(dataset(path, uid, values))
            data = template.bytes
        else:
            data = template.with_values({"MediaStorageSOPInstanceUID": uid, **values})
        path.write_bytes(data)
    return folder


@dataclass(frozen=True)
class Series:
    """The images of one series in a CT folder (file order)."""

    uid: str
    description: str
    slices: tuple  # ((path, dataset), ...)

    def describe(self) -> str:
        return (f"{self.uid or '(no SeriesInstanceUID)'} '{self.description}' "
                f"({len(self.slices)} image{'s' if len(self.slices) != 1 else ''})")


def _series_of(slices) -> list[Series]:
    """The series of a folder's files (by SeriesInstanceUID). A file without one among files that
    have one is an error naming it (a truncated file, or not an image), not a series of its own."""
    groups: dict[str, list] = {}
    uids = [str(ds.get("SeriesInstanceUID", "") or "").strip() for _, ds in slices]
    for (f, ds), uid in zip(slices, uids, strict=True):
        if not uid and any(uids):
            raise InputDataError(f, "no SeriesInstanceUID, unlike the folder's other files: a truncated file, or not "
                                    "a CT image? remove it from the folder or export the series again")
        groups.setdefault(uid, []).append((f, ds))
    return [Series(uid, str(members[0][1].get("SeriesDescription", "") or "").strip(), tuple(members))
            for uid, members in groups.items()]


def _not_a_volume(series: Series) -> str | None:
    """Why ``series`` is not a candidate for the volume (None: it is)."""
    for _, ds in series.slices:
        if "LOCALIZER" in [str(v).strip().upper() for v in (ds.get("ImageType") or [])]:
            return "a localizer (ImageType LOCALIZER)"
    if len(series.slices) == 1:
        return "a single image"
    iop = series.slices[0][1].get("ImageOrientationPatient")
    if iop is not None and len(iop) == 6:
        normal = np.cross(np.array(iop[:3], float), np.array(iop[3:], float))
        if abs(normal[2]) < AXIAL_MIN_COS * np.linalg.norm(normal):
            return f"not axial (slice normal {np.round(normal, 2).tolist()})"
    return None


def select_series(folder, slices, series: str | None = None) -> list:
    """The (path, dataset) pairs of the series to read from a CT folder's ``slices``: the one
    ``series`` names (SeriesInstanceUID, else SeriesDescription, case-insensitive), else the axial
    series with the most slices, skipping localizers (ImageType LOCALIZER), single images and
    series that are not axial. Every series left out is logged with the reason. An unknown name,
    a description shared by several series, no candidate or two candidates with the same number
    of slices is an :class:`InputDataError` listing the series of the folder."""
    groups = _series_of(slices)
    present = "; ".join(g.describe() for g in groups)
    column = "the shoulder sheet's ct_series column"
    series = str(series or "").strip()
    if series:
        hits = [g for g in groups if g.uid == series] or [g for g in groups if g.description.lower() == series.lower()]
        if not hits:
            raise InputDataError(folder, f"no series {series!r} ({column} names a SeriesInstanceUID or "
                                         f"SeriesDescription); the folder holds: {present}")
        if len(hits) > 1:
            raise InputDataError(folder, f"{len(hits)} series are described {series!r}: "
                                         f"{'; '.join(g.describe() for g in hits)}; name one by its "
                                         f"SeriesInstanceUID in {column}")
        chosen, why = hits[0], {g.uid: f"not the series {series!r} named in {column}" for g in groups}
    else:
        why = {g.uid: _not_a_volume(g) for g in groups}
        axial = [g for g in groups if why[g.uid] is None]
        if not axial:
            raise InputDataError(folder, "no axial CT series of several slices in the folder: "
                                         + "; ".join(f"{g.describe()}: {why[g.uid]}" for g in groups))
        most = max(len(g.slices) for g in axial)
        top = [g for g in axial if len(g.slices) == most]
        if len(top) > 1:
            raise InputDataError(folder, f"{len(top)} axial series with {most} slices each: "
                                         f"{'; '.join(g.describe() for g in top)}; name the one to use in {column} "
                                         "(its SeriesInstanceUID or SeriesDescription)")
        chosen = top[0]
        for g in axial:
            if g is not chosen:
                why[g.uid] = f"fewer slices than the series used ({len(g.slices)} < {most})"
    for g in groups:
        if g is not chosen:
            log.info("%s: series %s skipped: %s; using series %s", folder, g.describe(), why[g.uid], chosen.describe())
    return list(chosen.slices)


def read_ct_series(folder, spacing_tolerance_mm: float = 0.01, series: str | None = None) -> CTVolume:
    """Read a folder of CT slices into HU with its affine; see the module doc for the checks.
    ``series``: the SeriesInstanceUID or SeriesDescription of the series to read when the folder
    holds several (the shoulder sheet's ``ct_series``; None or empty: :func:`select_series`'s rule)."""
    folder = Path(folder)
    if not folder.is_dir():
        raise InputDataError(folder, "CT series folder not found")
    files = sorted(p for p in folder.iterdir() if p.is_file() and not p.name.startswith("."))
    if len(files) < 3:
        raise InputDataError(folder, f"CT series has {len(files)} slice file(s), at least 3 needed")
    slices = select_series(folder, [(f, open_dicom(f, with_pixels=True)) for f in files], series)
    if len(slices) < 3:
        raise InputDataError(folder, f"CT series has {len(slices)} slice file(s), at least 3 needed")
    for f, ds in slices:
        for tag in ("ImagePositionPatient", "ImageOrientationPatient", "PixelSpacing", "Rows", "Columns"):
            if tag not in ds:
                raise InputDataError(f, f"CT slice lacks DICOM tag {tag}")
        check_pixel_data(ds, f)
    ref = slices[0][1]
    iop = np.array(ref.ImageOrientationPatient, float)
    ps = tuple(float(v) for v in ref.PixelSpacing)
    for f, ds in slices[1:]:
        if not np.allclose(np.array(ds.ImageOrientationPatient, float), iop, atol=1e-4):
            raise InputDataError(f, "ImageOrientationPatient differs from the first slice")
        if (int(ds.Rows), int(ds.Columns)) != (int(ref.Rows), int(ref.Columns)):
            raise InputDataError(f, "matrix size differs from the first slice")
        if not np.allclose([float(v) for v in ds.PixelSpacing], ps, atol=1e-6):
            raise InputDataError(f, "PixelSpacing differs from the first slice")
    row_dir, col_dir = iop[:3], iop[3:]
    normal = np.cross(row_dir, col_dir)
    pos = np.array([[float(v) for v in ds.ImagePositionPatient] for _, ds in slices])
    depth = pos @ normal
    order = np.argsort(depth)
    depth = depth[order]
    slices = [slices[i] for i in order]
    gaps = np.diff(depth)
    if np.any(gaps < spacing_tolerance_mm):
        k = int(np.argmax(gaps < spacing_tolerance_mm))
        raise InputDataError(slices[k + 1][0], "two slices at the same position (duplicate slice)")
    step = float(np.median(gaps))
    bad = np.abs(gaps - step) > max(spacing_tolerance_mm, 0.01 * step)
    if bad.any():
        k = int(np.argmax(bad))
        # a gap of a whole number (>= 2) of steps is missing slices; anything else is irregular spacing
        n_steps = round(gaps[k] / step)
        whole = n_steps >= 2 and abs(gaps[k] - n_steps * step) <= max(spacing_tolerance_mm, 0.01 * step)
        kind = f"{n_steps - 1} missing slice(s)" if whole else "inconsistent slice spacing"
        raise InputDataError(folder, f"{kind}: spacing {gaps[k]:.3f} mm between {slices[k][0].name} and "
                                     f"{slices[k + 1][0].name}, {step:.3f} mm elsewhere")
    thickness = ref.get("SliceThickness")
    vol = np.empty((len(slices), int(ref.Rows), int(ref.Columns)), np.float32)
    for k, (f, ds) in enumerate(slices):
        arr = decode_pixels(ds, f).astype(np.float32)
        vol[k] = arr * float(ds.get("RescaleSlope", 1)) + float(ds.get("RescaleIntercept", 0))
    # index (k, i, j) -> position: p0 + k*step*normal + i*ps_row*col_dir + j*ps_col*row_dir
    # (DICOM: rows advance along the column direction cosine, columns along the row cosine)
    affine = np.eye(4)
    affine[:3, 0] = normal * step
    affine[:3, 1] = col_dir * ps[0]
    affine[:3, 2] = row_dir * ps[1]
    affine[:3, 3] = pos[order[0]]
    del thickness
    return CTVolume(str(folder), vol, affine, ps, step, str(ref.get("PatientID", "")))


def load_stl(path):
    """The STL surface at ``path``, read but not checked (an input error when the file is missing
    or unreadable); :func:`read_stl` and :func:`rtsa.geometry.stl.read_humerus_stl` check it."""
    import trimesh

    path = Path(path)
    if not path.is_file():
        raise InputDataError(path, "STL file not found")
    try:
        return trimesh.load_mesh(path, file_type="stl", process=True)
    except Exception as exc:
        raise InputDataError(path, f"not a readable STL file ({exc.__class__.__name__}: {exc})") from exc


def read_stl(path):
    """An STL surface given in place of a CT series; must be non-empty and watertight."""
    mesh = load_stl(path)
    check_mesh(mesh, path)
    return mesh


def check_mesh(mesh, path) -> None:
    if mesh is None or len(getattr(mesh, "faces", [])) == 0 or len(mesh.vertices) < 4:
        raise InputDataError(path, "surface mesh is empty")
    if not mesh.is_watertight:
        raise InputDataError(path, "surface mesh is not closed and manifold (not watertight)")
    if mesh.volume <= 0:
        raise InputDataError(path, "surface mesh encloses no volume (inverted or degenerate)")


def write_stl(mesh, path) -> Path:
    """Write the mesh as binary STL, atomically (a temporary file renamed on success)."""
    from rtsa.io.tables import atomic_path

    path = Path(path)
    with atomic_path(path) as tmp:
        mesh.export(tmp, file_type="stl")
    return path
