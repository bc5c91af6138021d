"""Reading and writing projection radiographs (DX/CR) as DICOM.

Pixel spacing rule (documented in docs/magnification.md, chosen in the config as
``spacing_tag``):

* ``PixelSpacing`` (0028,0030) is the spacing the device reports *in the patient plane*:
  the Philips device of the thesis writes ImagerPixelSpacing 0.143 mm and PixelSpacing
  0.136 mm, i.e. it already divides by an intrinsic magnification of 5.2 %. The thesis's
  magnification (11.9 % on average) is measured against PixelSpacing, so it is the default.
* ``ImagerPixelSpacing`` (0018,1164) is the spacing at the detector; magnification measured
  with it is the full geometric magnification source -> detector.

If the configured tag is absent and ``fallback`` is allowed, the other tag is converted:
PixelSpacing = ImagerPixelSpacing / EstimatedRadiographicMagnificationFactor (0018,1114) when
that factor is present, else ImagerPixelSpacing / ``device_correction`` (1.052 for the
thesis's device, 0.143 / 0.136). The conversion used is returned as ``spacing_source`` so it
is visible in the results. A file with neither tag raises :class:`MissingTagError`.

Encodings (docs/data-formats.md, "Encodings"): every transfer syntax pydicom reads the header
of, with the pixel data checked for completeness without decoding (:func:`check_pixel_data`):
native (implicit / explicit VR, deflated) and encapsulated (compressed) alike; the pixels are
decoded by pydicom's plugins of the pinned environment (GDCM, pylibjpeg-openjpeg, pydicom's
own RLE decoder). :func:`presentation_pixels` turns the stored values into values with the
same meaning whatever the file's Modality LUT and photometric interpretation: bright = dense.
"""

from __future__ import annotations

import datetime as _dt
import struct
import warnings
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pydicom
import pydicom.errors
from pydicom.datadict import tag_for_keyword
from pydicom.dataelem import DataElement
from pydicom.dataset import FileDataset, FileMetaDataset
from pydicom.filebase import DicomBytesIO
from pydicom.filewriter import write_data_element
from pydicom.pixels import apply_modality_lut, apply_voi_lut
from pydicom.uid import DeflatedExplicitVRLittleEndian, ExplicitVRLittleEndian, UID, generate_uid
from pydicom.valuerep import EXPLICIT_VR_LENGTH_32

from rtsa.errors import InputDataError, MissingTagError

DX_SOP_CLASS = "1.2.840.10008.5.1.4.1.1.1.1"  # Digital X-Ray Image Storage - For Presentation
SPACING_TAGS = ("PixelSpacing", "ImagerPixelSpacing")


@dataclass(frozen=True)
class Radiograph:
    """A projection radiograph: pixel data and the geometry needed to measure on it."""

    path: str
    pixels: np.ndarray | None  # presentation-ready, bright = dense (:func:`presentation_pixels`)
    spacing_mm: tuple[float, float]  # (row spacing, column spacing), mm per pixel
    spacing_source: str
    rows: int
    columns: int
    patient_id: str
    sex: str | None
    age_years: float | None


def _spacing_pair(value, path, tag) -> tuple[float, float]:
    try:
        pair = tuple(float(v) for v in value)
    except (TypeError, ValueError) as exc:
        raise InputDataError(path, f"{tag} is not numeric: {value!r}") from exc
    if len(pair) != 2 or not all(np.isfinite(pair)) or min(pair) <= 0:
        raise InputDataError(path, f"{tag} must be two positive numbers, got {value!r}")
    return pair  # type: ignore[return-value]


def pixel_spacing(
    ds: pydicom.Dataset,
    path: str | Path,
    tag: str,
    fallback: bool,
    device_correction: float,
) -> tuple[tuple[float, float], str]:
    """Return ((row, col) spacing in mm, how it was obtained) following the module's rule; ``tag``,
    ``fallback`` and ``device_correction`` are config magnification.spacing_tag, spacing_fallback,
    device_correction."""
    if tag not in SPACING_TAGS:
        raise ValueError(f"spacing tag must be one of {SPACING_TAGS}, got {tag!r}")
    other = SPACING_TAGS[1] if tag == SPACING_TAGS[0] else SPACING_TAGS[0]
    if tag in ds and ds.data_element(tag).value not in (None, ""):
        return _spacing_pair(ds.data_element(tag).value, path, tag), tag
    if not fallback or other not in ds or ds.data_element(other).value in (None, ""):
        missing = [tag] if not fallback else [tag, other]
        raise MissingTagError(path, missing)
    base = _spacing_pair(ds.data_element(other).value, path, other)
    ermf = ds.get("EstimatedRadiographicMagnificationFactor")
    if tag == "PixelSpacing":
        factor = float(ermf) if ermf not in (None, "") else device_correction
        how = (
            "ImagerPixelSpacing/EstimatedRadiographicMagnificationFactor"
            if ermf not in (None, "")
            else f"ImagerPixelSpacing/{device_correction:.4f}"
        )
        return (base[0] / factor, base[1] / factor), how
    factor = float(ermf) if ermf not in (None, "") else device_correction
    how = (
        "PixelSpacing*EstimatedRadiographicMagnificationFactor"
        if ermf not in (None, "")
        else f"PixelSpacing*{device_correction:.4f}"
    )
    return (base[0] * factor, base[1] * factor), how


def _age(ds: pydicom.Dataset) -> float | None:
    age = str(ds.get("PatientAge", "") or "")
    if len(age) == 4 and age[:3].isdigit():
        unit = {"Y": 1.0, "M": 1 / 12, "W": 7 / 365.25, "D": 1 / 365.25}.get(age[3])
        if unit is not None:
            return int(age[:3]) * unit
    birth, study = ds.get("PatientBirthDate"), ds.get("StudyDate")
    if birth and study:
        try:
            b = _dt.datetime.strptime(str(birth), "%Y%m%d")
            s = _dt.datetime.strptime(str(study), "%Y%m%d")
            return (s - b).days / 365.25
        except ValueError:
            return None
    return None


PIXEL_DATA = 0x7FE00010
_UNDEFINED_LENGTH = 0xFFFFFFFF
_GROUP_LENGTH = 0x00020000  # FileMetaInformationGroupLength


def open_dicom(path: str | Path, *, with_pixels: bool = False) -> pydicom.Dataset:
    """Read a DICOM file; the pixel data are deferred (not read) unless ``with_pixels``.

    A deflated file (Deflated Explicit VR Little Endian) is read whole: pydicom inflates it in
    memory, and a deferred element would be read back from the offset in the inflated data at
    that offset of the deflated file. An unreadable file is an :class:`InputDataError` naming
    it, with the reason in plain words (pydicom's own hints, such as "Use force=True", do not
    apply to a clinical file)."""
    try:
        ds = _dcmread(path, None if with_pixels else 1024)
        if not with_pixels and _transfer_syntax(ds) == DeflatedExplicitVRLittleEndian:
            ds = _dcmread(path, None)
        return ds
    except InputDataError:
        raise
    except pydicom.errors.InvalidDicomError as exc:
        raise InputDataError(path, "not a DICOM file (no DICOM file meta information / 'DICM' prefix)") from exc
    except zlib.error as exc:
        raise InputDataError(path, f"truncated or corrupt deflated file (Deflated Explicit VR Little Endian: {exc})"
                             ) from exc
    except Exception as exc:  # pydicom raises several types for unreadable files
        problem = str(exc).split(". Use force=True")[0]
        raise InputDataError(path, f"not a readable DICOM file ({exc.__class__.__name__}: {problem})") from exc


def _dcmread(path, defer_size) -> pydicom.Dataset:
    """pydicom's dcmread; a file that ends inside an element of undefined length (encapsulated
    pixel data, a sequence) is an :class:`InputDataError` (pydicom warns and returns a dataset
    without any element)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ds = pydicom.dcmread(path, defer_size=defer_size)
    for w in caught:
        if "End of file reached before delimiter" in str(w.message):
            raise InputDataError(path, "truncated file: it ends inside its encapsulated (compressed) pixel data "
                                       "or a sequence (no delimiter (FFFE,E0DD) before the end of the file)")
        warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    return ds


def _transfer_syntax(ds: pydicom.Dataset) -> UID | None:
    meta = getattr(ds, "file_meta", None)
    ts = meta.get("TransferSyntaxUID") if meta is not None else None
    return UID(str(ts)) if ts else None


_ITEM = b"\xfe\xff\x00\xe0"  # (FFFE,E000) Item, little endian
_SEQUENCE_DELIMITER = b"\xfe\xff\xdd\xe0"  # (FFFE,E0DD)


def _fragments(read, size: int | None) -> tuple[int, str | None]:
    """Walk the items of encapsulated pixel data (the Basic Offset Table, then the fragments):
    ``read(offset, n)`` gives n bytes from the start of the element's value, ``size`` its length
    (None: up to the sequence delimiter). Returns (number of fragments, problem or None)."""
    pos, n = 0, -1  # the first item is the Basic Offset Table
    while size is None or pos < size:
        head = read(pos, 8)
        if head[:4] == _SEQUENCE_DELIMITER:
            break
        if len(head) < 8:
            return max(n, 0), "its encapsulated (compressed) pixel data end before their sequence delimiter"
        if head[:4] != _ITEM:
            return max(n, 0), f"unexpected tag {head[:4].hex()} among the encapsulated pixel data's fragments"
        (length,) = struct.unpack_from("<L", head, 4)
        if length and len(read(pos + 7 + length, 1)) < 1:
            return max(n, 0), (f"fragment {n + 1} of the encapsulated (compressed) pixel data needs {length} "
                               "bytes, the file ends before")
        pos += 8 + length
        n += 1
    return max(n, 0), None


def check_pixel_data(ds: pydicom.Dataset, path: str | Path) -> None:
    """The file holds its whole pixel data, checked without decoding it: the PixelData element is
    there and ends inside the file (for a deflated file: inside the inflated data); native
    (uncompressed) data are as long as Rows x Columns x samples x frames x BitsAllocated / 8,
    encapsulated (compressed) data are items of whole length up to their sequence delimiter,
    with at least one fragment per frame. A truncated file is an :class:`InputDataError`."""
    ts = _transfer_syntax(ds)
    if PIXEL_DATA not in ds:
        raise InputDataError(path, "no pixel data (PixelData element missing)")
    raw = ds._dict[PIXEL_DATA]
    length = getattr(raw, "length", None)
    value_tell = getattr(raw, "value_tell", None)
    value = getattr(raw, "value", None)
    size = Path(path).stat().st_size
    if length == _UNDEFINED_LENGTH or (ts is not None and ts.is_encapsulated):
        if value is not None:  # read in full: pydicom stops at the delimiter (not in the value)
            n, problem = _fragments(lambda o, k: value[o:o + k], len(value))
        elif value_tell is not None:
            with open(path, "rb") as fh:
                def read(o, k):
                    fh.seek(value_tell + o)
                    return fh.read(k)
                n, problem = _fragments(read, None if length == _UNDEFINED_LENGTH else length)
        else:
            return
        if problem:
            raise InputDataError(path, f"truncated or corrupt file: {problem}")
        frames = int(ds.get("NumberOfFrames", 1) or 1)
        if n < frames:
            raise InputDataError(path, f"incomplete pixel data: {n} fragment(s) of compressed data for {frames} frame(s)")
        return
    if value is not None:  # read in full (with_pixels, or a deflated file): its length is what was there
        if length is not None and len(value) < length:
            raise InputDataError(path, f"truncated file: its pixel data hold {len(value)} of their {length} bytes")
        length, end_ok = len(value), True
    elif length is None or value_tell is None:  # already converted
        data = ds.PixelData
        length, end_ok = len(data or b""), True
    else:
        end_ok = value_tell + length <= size
    if not end_ok:
        raise InputDataError(path, f"truncated file: its pixel data need {value_tell + length} bytes, "
                                   f"the file has {size}")
    try:
        expected = (int(ds.Rows) * int(ds.Columns) * int(ds.get("SamplesPerPixel", 1))
                    * int(ds.get("NumberOfFrames", 1) or 1) * int(ds.get("BitsAllocated", 16))) // 8
    except (TypeError, ValueError):
        return
    if length < expected:
        raise InputDataError(path, f"incomplete pixel data: {length} bytes, {ds.Rows} x {ds.Columns} pixels "
                                   f"need {expected}")


def decode_pixels(ds: pydicom.Dataset, path: str | Path) -> np.ndarray:
    """The stored values of the file's pixel data (``ds.pixel_array``); a file the environment has
    no decoder for, or whose compressed data cannot be decoded, is an :class:`InputDataError`
    naming the transfer syntax and what to do."""
    try:
        return ds.pixel_array
    except Exception as exc:
        ts = _transfer_syntax(ds)
        name = f"{ts.name} ({ts})" if ts is not None else "unknown transfer syntax"
        if "missing dependencies" in str(exc) or isinstance(exc, NotImplementedError):
            raise InputDataError(path, f"pixel data cannot be decoded: no decoder for {name} in this environment; "
                                       "install the pinned environment (requirements.txt: python-gdcm, pylibjpeg, "
                                       "pylibjpeg-openjpeg), or export the file uncompressed (Explicit VR Little "
                                       "Endian)") from exc
        problem = str(exc).splitlines()[0] if str(exc) else exc.__class__.__name__
        raise InputDataError(path, f"pixel data cannot be decoded ({name}: {problem}); the file is corrupt or "
                                   "truncated: export it again") from exc


GREYSCALE = ("MONOCHROME1", "MONOCHROME2")


def _stored_range(ds: pydicom.Dataset) -> tuple[int, int]:
    bits = int(ds.get("BitsStored", ds.get("BitsAllocated", 16)) or 16)
    if int(ds.get("PixelRepresentation", 0) or 0) == 1:
        return -(2 ** (bits - 1)), 2 ** (bits - 1) - 1
    return 0, 2 ** bits - 1


def _lut_range(item) -> tuple[int, int]:
    """Output range of a Modality or VOI LUT Sequence item: its LUT Descriptor's bit depth."""
    return 0, 2 ** int(item.LUTDescriptor[2]) - 1


def presentation_pixels(ds: pydicom.Dataset, stored: np.ndarray, path: str | Path | None = None, *,
                        voi: bool = False) -> np.ndarray:
    """The radiograph's pixels with one meaning for every file: bright = dense (metal brightest).

    1. **Modality LUT** (pydicom's ``apply_modality_lut``): a Modality LUT Sequence, or
       RescaleSlope / RescaleIntercept when they are not the identity (1, 0).
    2. **VOI LUT** (pydicom's ``apply_voi_lut``: a VOI LUT Sequence, else WindowCenter /
       WindowWidth) only with ``voi=True``. The readers do not apply it: a window is a display
       choice, and everything outside it is clipped - metal above a bone window becomes one flat
       value, so the implant's edge profile (which the automatic reader fits) is cut off or gone;
       a VOI LUT Sequence clips and requantises alike. Both are increasing (a VOI LUT in
       practice), so leaving them out does not change which way is bright; the edge reader needs
       the unclipped values (docs/data-formats.md, "Encodings and variants").
    3. **Photometric interpretation**: MONOCHROME1 (minimum = white) is inverted over the range of
       the values of step 1 (or 2): ``low + high - value``, so a MONOCHROME1 file whose stored
       values are ``(2^BitsStored - 1) - v`` gives exactly ``v``. pydicom's
       ``apply_presentation_lut`` is not used for it: it inverts only for Presentation LUT Shape
       INVERSE, around the image's own maximum. Presentation LUT Shape INVERSE on a MONOCHROME1
       file is the DX standard's statement of this same inversion (applied once); a Presentation
       LUT on a MONOCHROME2 file is a display choice and ignored.

    The demo's files (MONOCHROME2, no rescale) come back as they are stored (the same array).
    Another photometric interpretation (RGB, PALETTE COLOR, YBR) is an :class:`InputDataError`."""
    pi = str(ds.get("PhotometricInterpretation", "MONOCHROME2") or "MONOCHROME2").strip().upper()
    if pi not in GREYSCALE:
        raise InputDataError(path, f"photometric interpretation {pi}: a radiograph must be greyscale (MONOCHROME1 "
                                   "or MONOCHROME2); export it from the PACS as a greyscale DICOM")
    arr = stored
    low, high = _stored_range(ds)
    if ds.get("ModalityLUTSequence"):
        arr = apply_modality_lut(arr, ds)
        low, high = _lut_range(ds.ModalityLUTSequence[0])
    elif "RescaleSlope" in ds and "RescaleIntercept" in ds and (float(ds.RescaleSlope), float(ds.RescaleIntercept)) != (1.0, 0.0):
        arr = apply_modality_lut(arr, ds)
        slope, intercept = float(ds.RescaleSlope), float(ds.RescaleIntercept)
        low, high = sorted((low * slope + intercept, high * slope + intercept))
    if voi:
        if ds.get("VOILUTSequence"):
            low, high = _lut_range(ds.VOILUTSequence[0])
        arr = apply_voi_lut(arr, ds)  # windowing keeps the range of step 1
    if pi == "MONOCHROME1":
        if arr.dtype.kind in "ui":
            arr = arr.astype(np.int32 if max(abs(low), abs(high)) < 2 ** 30 else np.int64)
        arr = (low + high) - arr
    return arr


def read_radiograph(
    path: str | Path,
    spacing_tag: str,
    fallback: bool,
    device_correction: float,
    with_pixels: bool = False,
) -> Radiograph:
    """Read a radiograph's header (and optionally its pixels, presentation-ready: bright = dense,
    :func:`presentation_pixels`); the spacing arguments as :func:`pixel_spacing`'s; errors name
    the file and problem."""
    path = Path(path)
    if not path.is_file():
        raise InputDataError(path, "DICOM file not found")
    ds = open_dicom(path, with_pixels=with_pixels)
    for tag in ("Rows", "Columns"):
        if tag not in ds:
            raise MissingTagError(path, [tag])
    check_pixel_data(ds, path)
    spacing, source = pixel_spacing(ds, path, spacing_tag, fallback, device_correction)
    pixels = presentation_pixels(ds, decode_pixels(ds, path), path) if with_pixels else None
    sex = str(ds.get("PatientSex", "") or "") or None
    return Radiograph(
        path=str(path),
        pixels=pixels,
        spacing_mm=spacing,
        spacing_source=source,
        rows=int(ds.Rows),
        columns=int(ds.Columns),
        patient_id=str(ds.get("PatientID", "")),
        sex=sex,
        age_years=_age(ds),
    )


def distance_source_to_detector(path: str | Path, ds: pydicom.Dataset | None = None) -> float | None:
    """The film's source-image distance SID in mm: DistanceSourceToDetector (0018,1110), "distance
    in mm from source to detector center" (DICOM PS3.3, the DX, CR and XA/XRF modules alike);
    None when the file has no such tag (or it is empty). A value that is not one positive number
    is an :class:`InputDataError` naming the file. Header only (pixels are not read); ``ds``: the
    file's dataset when the caller has already opened it."""
    ds = open_dicom(path) if ds is None else ds
    value = ds.get("DistanceSourceToDetector")
    if value is None or value == "":
        return None
    try:
        sid = float(value)
    except (TypeError, ValueError) as exc:
        raise InputDataError(path, f"DistanceSourceToDetector (0018,1110) is not a number: {value!r}") from exc
    if not np.isfinite(sid) or sid <= 0:
        raise InputDataError(path, f"DistanceSourceToDetector (0018,1110) must be a positive distance [mm], got {value!r}")
    return sid


def write_radiograph(
    path: str | Path,
    pixels: np.ndarray,
    *,
    patient_id: str,
    sex: str,
    age_years: int,
    study_date: _dt.date,
    pixel_spacing_mm: float | None,
    imager_pixel_spacing_mm: float | None,
    body_part: str = "SHOULDER",
    view: str = "AP",
    laterality: str | None = None,
    manufacturer: str = "Philips Medical Systems",
    model: str = "DigitalDiagnost",
    description: str = "Shoulder AP",
    uid_seed: str | None = None,
    photometric: str = "MONOCHROME2",
    window: tuple[float, float] = (2048, 4096),
) -> Path:
    """Write a 16-bit (12 bits stored) DX image with the tags a clinical device writes.

    ``pixel_spacing_mm`` / ``imager_pixel_spacing_mm`` set to ``None`` leave the tag out (the
    demo's deliberately defective file). With ``uid_seed`` the UIDs are derived from it, so
    the same seed writes the same bytes. ``photometric``: MONOCHROME2 (bright = dense) or
    MONOCHROME1 (``pixels`` are then the stored values, minimum = white); ``window``: the
    WindowCenter and WindowWidth written.
    """
    if photometric not in GREYSCALE:
        raise ValueError(f"photometric must be one of {GREYSCALE}, got {photometric!r}")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    pixels = np.asarray(pixels)
    if pixels.ndim != 2:
        raise ValueError("a radiograph is a 2D array")
    pixels = np.clip(pixels, 0, 4095).astype(np.uint16)
    meta = FileMetaDataset()
    meta.MediaStorageSOPClassUID = DX_SOP_CLASS
    def _uid(kind):
        return generate_uid(entropy_srcs=[uid_seed, kind]) if uid_seed is not None else generate_uid()

    uid = _uid("instance")
    meta.MediaStorageSOPInstanceUID = uid
    meta.TransferSyntaxUID = ExplicitVRLittleEndian
    ds = FileDataset(str(path), {}, file_meta=meta, preamble=b"\0" * 128)
    ds.SOPClassUID = DX_SOP_CLASS
    ds.SOPInstanceUID = uid
    ds.StudyInstanceUID = _uid("study")
    ds.SeriesInstanceUID = _uid("series")
    ds.Modality = "DX"
    ds.Manufacturer = manufacturer
    ds.ManufacturerModelName = model
    ds.StudyDate = study_date.strftime("%Y%m%d")
    ds.SeriesDate = ds.StudyDate
    ds.ContentDate = ds.StudyDate
    ds.StudyDescription = description
    ds.PatientID = patient_id
    ds.PatientName = f"Anonymous^{patient_id}"
    ds.PatientSex = sex
    ds.PatientAge = f"{int(age_years):03d}Y"
    birth = _dt.date(study_date.year - int(age_years), 1, 1)
    ds.PatientBirthDate = birth.strftime("%Y%m%d")
    ds.BodyPartExamined = body_part
    ds.ViewPosition = view
    if laterality:
        ds.ImageLaterality = laterality
    ds.PresentationIntentType = "FOR PRESENTATION"
    ds.Rows, ds.Columns = pixels.shape
    ds.SamplesPerPixel = 1
    ds.PhotometricInterpretation = photometric
    ds.BitsAllocated = 16
    ds.BitsStored = 12
    ds.HighBit = 11
    ds.PixelRepresentation = 0
    ds.PixelAspectRatio = [1, 1]
    if imager_pixel_spacing_mm is not None:
        ds.ImagerPixelSpacing = [imager_pixel_spacing_mm, imager_pixel_spacing_mm]
    if pixel_spacing_mm is not None:
        ds.PixelSpacing = [pixel_spacing_mm, pixel_spacing_mm]
    if imager_pixel_spacing_mm is not None and pixel_spacing_mm is not None:
        ds.EstimatedRadiographicMagnificationFactor = round(imager_pixel_spacing_mm / pixel_spacing_mm, 4)
    ds.WindowCenter, ds.WindowWidth = window
    ds.PixelData = pixels.tobytes()
    ds.save_as(path, enforce_file_format=True)
    return path


class EncodedFile:
    """The bytes pydicom writes for ``ds.save_as(path, enforce_file_format=True)`` (a file in
    Explicit VR Little Endian without sequences), split into its elements, to write many files
    that differ from it in a few elements without pydicom's per-file cost: :meth:`with_values`
    re-encodes only the given elements (with pydicom's own element writer, VR as written here)
    and the file-meta group length, so a file's bytes are those ``save_as`` writes for the
    dataset with those values (tests/test_demo_speedups_give_the_same_bytes.py checks this)."""

    def __init__(self, ds: pydicom.Dataset):
        buf = DicomBytesIO()
        ds.save_as(buf, enforce_file_format=True)
        data = buf.getvalue()
        if data[128:132] != b"DICM" or str(ds.file_meta.TransferSyntaxUID) != ExplicitVRLittleEndian:
            raise ValueError("EncodedFile needs a file in Explicit VR Little Endian")
        self.bytes = data
        self._head = data[:132]
        self._tags, self._vrs, self._elems = [], [], []
        pos = 132
        while pos < len(data):
            group, elem = struct.unpack_from("<HH", data, pos)
            vr = data[pos + 4:pos + 6].decode("ascii")
            if vr in EXPLICIT_VR_LENGTH_32:
                (length,) = struct.unpack_from("<L", data, pos + 8)
                end = pos + 12 + length
            else:
                (length,) = struct.unpack_from("<H", data, pos + 6)
                end = pos + 8 + length
            if length == _UNDEFINED_LENGTH or vr == "SQ":
                raise ValueError("EncodedFile does not split sequences or undefined lengths")
            self._tags.append((group << 16) | elem)
            self._vrs.append(vr)
            self._elems.append(data[pos:end])
            pos = end
        self._index = {t: i for i, t in enumerate(self._tags)}

    def with_values(self, values: dict[str, object]) -> bytes:
        """The file's bytes with the elements ``values`` (keyword -> value, as it would be
        assigned to the dataset or its file meta) re-encoded; each must be in the file."""
        elems = list(self._elems)
        for keyword, value in values.items():
            tag = tag_for_keyword(keyword)
            if tag not in self._index or tag == _GROUP_LENGTH:
                raise ValueError(f"EncodedFile.with_values: {keyword} is not an element to re-encode in this file")
            i = self._index[tag]
            fp = DicomBytesIO()
            fp.is_little_endian, fp.is_implicit_VR = True, False
            write_data_element(fp, DataElement(tag, self._vrs[i], value))
            elems[i] = fp.getvalue()
        if _GROUP_LENGTH in self._index:
            i = self._index[_GROUP_LENGTH]
            meta = sum(len(e) for t, e in zip(self._tags, elems) if t >> 16 == 2 and t != _GROUP_LENGTH)
            elems[i] = self._elems[i][:8] + struct.pack("<L", meta)
        return self._head + b"".join(elems)
