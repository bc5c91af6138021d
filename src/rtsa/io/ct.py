"""CT series (DICOM slices) and STL surface meshes.

A CT series is a folder of single-slice DICOM files (CT Image Storage). Reading sorts the
slices along the slice normal (from ImageOrientationPatient and ImagePositionPatient), checks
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
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pydicom
from pydicom.dataset import FileDataset, FileMetaDataset
from pydicom.uid import ExplicitVRLittleEndian, generate_uid

from rtsa.errors import InputDataError
from rtsa.io.dicom import EncodedFile

CT_SOP_CLASS = "1.2.840.10008.5.1.4.1.1.2"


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


def read_ct_series(folder, spacing_tolerance_mm: float = 0.01) -> CTVolume:
    """Read a folder of CT slices into HU with its affine; see the module doc for the checks."""
    folder = Path(folder)
    if not folder.is_dir():
        raise InputDataError(folder, "CT series folder not found")
    files = sorted(p for p in folder.iterdir() if p.is_file() and not p.name.startswith("."))
    if len(files) < 3:
        raise InputDataError(folder, f"CT series has {len(files)} slice file(s), at least 3 needed")
    slices = []
    for f in files:
        try:
            ds = pydicom.dcmread(f)
        except Exception as exc:
            raise InputDataError(f, f"not a readable DICOM file ({exc.__class__.__name__})") from exc
        for tag in ("ImagePositionPatient", "ImageOrientationPatient", "PixelSpacing", "Rows", "Columns"):
            if tag not in ds:
                raise InputDataError(f, f"CT slice lacks DICOM tag {tag}")
        slices.append((f, ds))
    ref = slices[0][1]
    iop = np.array(ref.ImageOrientationPatient, float)
    ps = tuple(float(v) for v in ref.PixelSpacing)
    series = str(ref.get("SeriesInstanceUID", ""))
    for f, ds in slices[1:]:
        if str(ds.get("SeriesInstanceUID", "")) != series:
            raise InputDataError(f, "slice belongs to another series (SeriesInstanceUID differs)")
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
        try:
            arr = ds.pixel_array.astype(np.float32)
        except Exception as exc:
            raise InputDataError(f, f"pixel data cannot be decoded ({exc})") from exc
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
