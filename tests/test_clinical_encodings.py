"""The demo's own files re-encoded as PACS and spreadsheets write them read as the same numbers
(docs/data-formats.md, "Encodings"): radiographs and CT series in every standard lossless
transfer syntax, MONOCHROME1 and rescaled radiographs, CT folders with a scout or a second series,
sheets as CSV (comma, semicolon with decimal commas) and .xlsx. Lossless variants give exactly the
same magnification (manual readings), automatic reading, HU volume and parsed sheet.

The test files are the project's own writers' (rtsa.io.dicom.write_radiograph,
rtsa.io.ct.write_ct_series) re-encoded: by pydicom (deflate, implicit VR, RLE; JPEG 2000 with
pylibjpeg-openjpeg) and, for JPEG lossless (process 14, .4.57 / .4.70) and JPEG-LS, for which
pydicom 3 has no encoder in the pinned environment, and for Explicit VR Big Endian (which
pydicom does not convert to), by GDCM (python-gdcm's ImageChangeTransferSyntax); the tests check that the codestream is what its transfer syntax
says (JPEG SOF3 = lossless, JPEG-LS SOF55). A third-party JPEG-LS file shipped with pydicom
(MR_small_jpeg_ls_lossless.dcm, against its uncompressed MR_small.dcm) checks the decoder on a
codestream not written by GDCM."""

from __future__ import annotations

import datetime as dt
import logging
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pydicom
import pytest
from pydicom.uid import (UID, DeflatedExplicitVRLittleEndian, ExplicitVRBigEndian, ExplicitVRLittleEndian,
                         HTJ2KLossless, HTJ2KLosslessRPCL, ImplicitVRLittleEndian, JPEG2000Lossless, JPEGLossless,
                         JPEGLosslessSV1, JPEGLSLossless, RLELossless, generate_uid)

from conftest import film_spacing, measure_study_kw, project_config, spacing_kw
from rtsa.errors import InputDataError

SPACING = 0.136
MAGNIFICATION = project_config()["magnification"]
WIDTH_PX = 1.12 * 36.6 / SPACING  # a 12 % magnification
CENTRE, ANGLE = (256.0, 256.0), 0.2
AXIS = np.array([np.sin(ANGLE), np.cos(ANGLE)])
NORMAL = np.array([AXIS[1], -AXIS[0]])
# the main observer's clicks: on the edges of the rendered implant, 60 px apart along it
LAT = np.array([np.array(CENTRE) + t * AXIS + WIDTH_PX / 2 * NORMAL for t in (-60.0, 0.0, 60.0)])
MED = np.array([np.array(CENTRE) + t * AXIS - WIDTH_PX / 2 * NORMAL for t in (-60.0, 0.0, 60.0)])

LOSSLESS = [ImplicitVRLittleEndian, DeflatedExplicitVRLittleEndian, ExplicitVRBigEndian, RLELossless,
            JPEG2000Lossless, JPEGLSLossless, JPEGLossless, JPEGLosslessSV1]
GDCM_ENCODED = {JPEGLossless: "JPEGLosslessProcess14", JPEGLosslessSV1: "JPEGLosslessProcess14_1",
                JPEGLSLossless: "JPEGLSLossless", ExplicitVRBigEndian: "ExplicitVRBigEndian"}
SOF = {JPEGLossless: b"\xff\xc3", JPEGLosslessSV1: b"\xff\xc3", JPEGLSLossless: b"\xff\xf7"}  # SOF3, SOF55


# ------------------------------------------------------------------------------ re-encoding
def reencode(src: Path, dst: Path, ts: UID) -> Path:
    """``src`` (Explicit VR Little Endian) written again in transfer syntax ``ts``."""
    dst.parent.mkdir(parents=True, exist_ok=True)
    if ts in GDCM_ENCODED:
        import gdcm

        reader = gdcm.ImageReader()
        reader.SetFileName(str(src))
        assert reader.Read()
        change = gdcm.ImageChangeTransferSyntax()
        change.SetTransferSyntax(gdcm.TransferSyntax(getattr(gdcm.TransferSyntax, GDCM_ENCODED[ts])))
        change.SetInput(reader.GetImage())
        assert change.Change()
        writer = gdcm.ImageWriter()
        writer.SetFileName(str(dst))
        writer.SetFile(reader.GetFile())
        writer.SetImage(change.GetOutput())
        assert writer.Write()
        ds = pydicom.dcmread(dst)
        assert ds.file_meta.TransferSyntaxUID == ts
        if ts in SOF:
            frame = next(pydicom.encaps.generate_frames(ds.PixelData, number_of_frames=1))
            assert frame[:2] == b"\xff\xd8" and SOF[ts] in frame[:200]  # a lossless JPEG / JPEG-LS codestream
        return dst
    ds = pydicom.dcmread(src)
    if ts.is_compressed:
        ds.compress(ts)
    else:
        ds.file_meta.TransferSyntaxUID = ts
    ds.save_as(dst, enforce_file_format=True)
    assert pydicom.dcmread(dst).file_meta.TransferSyntaxUID == ts
    return dst


# ------------------------------------------------------------------------------ radiographs
@pytest.fixture(scope="module")
def radiograph(tmp_path_factory) -> Path:
    """A demo-like 512 x 512 radiograph (the demo's renderer and writer), Explicit VR Little Endian."""
    from rtsa.demo.films import render_radiograph
    from rtsa.io.dicom import write_radiograph

    img = render_radiograph(np.random.default_rng([99, 1]), 512, 512, WIDTH_PX, ANGLE, CENTRE)
    return write_radiograph(tmp_path_factory.mktemp("radiograph") / "A.dcm", img, patient_id="PA", sex="F",
                            age_years=70, study_date=dt.date(2015, 3, 1), uid_seed="encodings", **film_spacing())


def readings(folder: Path, dicom: Path, name: str = "A.dcm") -> tuple[pd.DataFrame, pd.DataFrame, str]:
    """A one-image study of ``dicom`` in ``folder``: (manual readings of measure_study, the
    automatic reading's table without its time, the automatic reading's annotation file)."""
    from rtsa.magnification.annotations import write_edge_annotation
    from rtsa.magnification.autoread import AutoreadSettings, autoread_study
    from rtsa.magnification.measure import measure_study

    (folder / "dicom").mkdir(parents=True, exist_ok=True)
    shutil.copy(dicom, folder / "dicom" / name)
    pd.DataFrame([{"image_id": "A", "patient_id": "PA", "sex": "F", "age": 70, "height_cm": 165, "weight_kg": 70,
                   "file": f"dicom/{name}"}]).to_csv(folder / "radiographs.tsv", sep="\t", index=False)
    write_edge_annotation(folder / "annotations" / "A" / "main.csv", LAT, MED)
    _, per_image, excl = measure_study(folder / "radiographs.tsv", folder, folder / "annotations", **measure_study_kw())
    assert excl.empty, excl.to_dict("records")
    auto = autoread_study(folder / "radiographs.tsv", folder, folder / "auto", AutoreadSettings.from_config(MAGNIFICATION),
                          observer="auto", **{k: MAGNIFICATION[k] for k in ("spacing_tag", "spacing_fallback",
                                                                              "device_correction")})
    csv = folder / "auto" / "A" / "auto.csv"
    return per_image, auto.drop(columns="seconds"), csv.read_text() if csv.is_file() else ""


@pytest.fixture(scope="module")
def reference(radiograph, tmp_path_factory):
    out = readings(tmp_path_factory.mktemp("reference"), radiograph)
    assert out[1]["status"].iloc[0] == "read", out[1]["reason"].iloc[0]
    return out


def assert_same_readings(got, ref):
    pd.testing.assert_frame_equal(got[0], ref[0])  # the same magnification per image (manual readings)
    pd.testing.assert_frame_equal(got[1], ref[1])  # the same automatic reading
    assert got[2] == ref[2]  # and the same automatic edge points


@pytest.mark.parametrize("ts", LOSSLESS, ids=lambda ts: ts.keyword)
def test_a_radiograph_in_a_lossless_transfer_syntax_gives_the_same_readings(radiograph, reference, tmp_path, ts):
    from rtsa.io.dicom import read_radiograph

    path = reencode(radiograph, tmp_path / "enc.dcm", ts)
    assert np.array_equal(read_radiograph(path, **spacing_kw(), with_pixels=True).pixels,
                          read_radiograph(radiograph, **spacing_kw(), with_pixels=True).pixels)
    assert_same_readings(readings(tmp_path / "study", path), reference)


def test_a_radiograph_without_the_dcm_suffix_gives_the_same_readings(radiograph, reference, tmp_path):
    assert_same_readings(readings(tmp_path / "study", radiograph, name="IM00001"), reference)


def test_every_standard_lossless_transfer_syntax_has_a_decoder():
    """The pinned environment decodes every lossless transfer syntax of DICOM PS3.5 (Annex A) that
    pydicom 3 knows: native, deflated, RLE, JPEG lossless (process 14, .4.57 and .4.70), JPEG-LS,
    JPEG 2000 and HTJ2K lossless (docs/data-formats.md)."""
    from pydicom.pixels import get_decoder

    for ts in (ImplicitVRLittleEndian, ExplicitVRLittleEndian, DeflatedExplicitVRLittleEndian, ExplicitVRBigEndian,
               RLELossless, JPEGLossless, JPEGLosslessSV1, JPEGLSLossless, JPEG2000Lossless, HTJ2KLossless,
               HTJ2KLosslessRPCL):
        assert get_decoder(ts).is_available, f"no decoder for {ts.name} ({ts})"


def test_a_third_party_jpeg_ls_file_decodes_to_its_uncompressed_original():
    from pydicom.data import get_testdata_file

    from rtsa.io.dicom import decode_pixels

    jls = get_testdata_file("MR_small_jpeg_ls_lossless.dcm")
    ds = pydicom.dcmread(jls)
    assert ds.file_meta.TransferSyntaxUID == JPEGLSLossless
    assert np.array_equal(decode_pixels(ds, jls), pydicom.dcmread(get_testdata_file("MR_small.dcm")).pixel_array)


def test_a_truncated_compressed_or_deflated_radiograph_is_a_truncated_file(radiograph, tmp_path):
    """Truncation is still told apart from a missing tag (pydicom reads an encapsulated file cut
    short as a dataset without any element; a cut deflated file does not inflate)."""
    from rtsa.io.dicom import read_radiograph

    for ts, words in ((JPEG2000Lossless, "truncated file"), (DeflatedExplicitVRLittleEndian, "truncated or corrupt")):
        path = reencode(radiograph, tmp_path / f"{ts.keyword}.dcm", ts)
        path.write_bytes(path.read_bytes()[:-1000])
        for with_pixels in (False, True):
            with pytest.raises(InputDataError, match=str(path)) as err:
                read_radiograph(path, **spacing_kw(), with_pixels=with_pixels)
            assert words in str(err.value)


def test_a_radiograph_without_a_decoder_says_which_syntax_and_what_to_do(radiograph, tmp_path, monkeypatch):
    from rtsa.io.dicom import read_radiograph

    path = reencode(radiograph, tmp_path / "jpeg.dcm", JPEGLosslessSV1)

    def missing(self, *a, **k):
        raise RuntimeError("Unable to decompress 'JPEG Lossless' pixel data because all plugins are missing "
                           "dependencies")

    monkeypatch.setattr(pydicom.Dataset, "pixel_array", property(missing))
    with pytest.raises(InputDataError, match=str(path)) as err:
        read_radiograph(path, **spacing_kw(), with_pixels=True)
    assert "1.2.840.10008.1.2.4.70" in str(err.value) and "requirements.txt" in str(err.value)


# ------------------------------------------------------------------------------ photometric interpretation
def _variant(src: Path, dst: Path, stored, **tags) -> Path:
    ds = pydicom.dcmread(src)
    for keyword, value in tags.items():
        setattr(ds, keyword, value)
    ds.PixelData = np.asarray(stored, dtype=np.uint16).tobytes()
    ds.save_as(dst, enforce_file_format=True)
    return dst


def _modality_lut(first: int):
    item = pydicom.Dataset()
    item.LUTDescriptor = [4096, first, 16]
    item.add_new("LUTData", "OW", np.arange(4096, dtype="<u2").tobytes())
    item.ModalityLUTType = "US"
    return pydicom.Sequence([item])


GREYSCALE_VARIANTS = {
    # stored values and tags; each maps back to exactly the original values (bright = dense)
    "monochrome1": (lambda v: 4095 - v, {"PhotometricInterpretation": "MONOCHROME1"}),
    "monochrome1_inverse_shape": (lambda v: 4095 - v, {"PhotometricInterpretation": "MONOCHROME1",
                                                       "PresentationLUTShape": "INVERSE"}),
    "monochrome2_rescaled": (lambda v: 2 * (v + 100), {"BitsStored": 16, "HighBit": 15, "RescaleSlope": 0.5,
                                                       "RescaleIntercept": -100, "RescaleType": "US"}),
    "monochrome1_rescaled": (lambda v: 65335 - 2 * v, {"PhotometricInterpretation": "MONOCHROME1", "BitsStored": 16,
                                                       "HighBit": 15, "RescaleSlope": 0.5, "RescaleIntercept": -100,
                                                       "RescaleType": "US"}),
    "modality_lut_sequence": (lambda v: v + 1000, {"BitsStored": 13, "HighBit": 12,
                                                   "ModalityLUTSequence": _modality_lut(1000)}),
    "narrow_window": (lambda v: v, {"WindowCenter": 1200, "WindowWidth": 800}),
}


@pytest.mark.parametrize("case", sorted(GREYSCALE_VARIANTS))
def test_monochrome1_rescaled_or_windowed_radiographs_give_the_same_readings(radiograph, reference, tmp_path, case):
    from rtsa.io.dicom import read_radiograph

    stored, tags = GREYSCALE_VARIANTS[case]
    original = pydicom.dcmread(radiograph).pixel_array.astype(np.int64)
    path = _variant(radiograph, tmp_path / "variant.dcm", stored(original), **tags)
    assert np.array_equal(read_radiograph(path, **spacing_kw(), with_pixels=True).pixels, original)
    assert_same_readings(readings(tmp_path / "study", path), reference)


def test_the_window_is_not_applied_because_it_clips_the_metal(radiograph):
    """Why the readers leave WindowCenter / WindowWidth out (rtsa.io.dicom.presentation_pixels):
    a bone window (1200 / 800) flattens the implant at the window's top and moves the automatic
    reading's edge distance by pixels; a wider soft-tissue window leaves no edge to read."""
    from rtsa.io.dicom import presentation_pixels
    from rtsa.magnification.autoread import AutoreadSettings, read_edges

    settings = AutoreadSettings.from_config(MAGNIFICATION)
    ds = pydicom.dcmread(radiograph)
    unwindowed = read_edges(presentation_pixels(ds, ds.pixel_array), SPACING, settings)
    ds.WindowCenter, ds.WindowWidth = 1200, 800
    windowed = presentation_pixels(ds, ds.pixel_array, voi=True)
    assert (windowed == windowed.max()).mean() > 0.3  # the implant and more: one flat value
    moved = read_edges(windowed, SPACING, settings)
    assert unwindowed.status == "read" and abs(unwindowed.diameter_px - WIDTH_PX) < 0.5
    assert moved.status == "refused" or abs(moved.diameter_px - unwindowed.diameter_px) > 1.0
    ds.WindowCenter, ds.WindowWidth = 1000, 1000
    assert read_edges(presentation_pixels(ds, ds.pixel_array, voi=True), SPACING, settings).status == "refused"


def test_a_colour_radiograph_is_refused_with_what_to_do(radiograph, tmp_path):
    from rtsa.io.dicom import presentation_pixels

    ds = pydicom.dcmread(radiograph)
    ds.PhotometricInterpretation = "RGB"
    with pytest.raises(InputDataError, match="must be greyscale"):
        presentation_pixels(ds, np.zeros((4, 4, 3), np.uint8), radiograph)


# ------------------------------------------------------------------------------ CT series
def _ball(n=16, size=64, radius=5.0):
    """A bright ball in ``n`` slices of ``size`` x ``size`` (OpenJPEG encodes no smaller images)."""
    z, y, x = np.mgrid[0:n, 0:size, 0:size].astype(float)
    r = np.sqrt((x - (size - 1) / 2) ** 2 + (y - (size - 1) / 2) ** 2 + (z - (n - 1) / 2) ** 2)
    return 1400.0 / (1 + np.exp((r - radius) / 0.6)) - 100.0


def _series(folder, hu, *, slice_mm=1.5, seed="ct", description=None, prefix="slice"):
    from rtsa.io.ct import write_ct_series

    tmp = folder.parent / f".{folder.name}-{seed}"
    write_ct_series(tmp, hu, origin=(-10.0, -20.0, -300.0), pixel_mm=0.8, slice_mm=slice_mm, patient_id="P1",
                    sex="F", age_years=70, uid_seed=seed)
    folder.mkdir(parents=True, exist_ok=True)
    for f in sorted(tmp.iterdir()):
        ds = pydicom.dcmread(f)
        if description is not None:
            ds.SeriesDescription = description
        ds.save_as(folder / f"{prefix}_{f.name}", enforce_file_format=True)
    shutil.rmtree(tmp)
    return pydicom.dcmread(next(folder.glob(f"{prefix}_*"))).SeriesInstanceUID


@pytest.fixture(scope="module")
def ct_folder(tmp_path_factory):
    from rtsa.io.ct import write_ct_series

    folder = tmp_path_factory.mktemp("ct") / "ct"
    write_ct_series(folder, _ball(), origin=(-10.0, -20.0, -300.0), pixel_mm=0.8, slice_mm=1.5, patient_id="P1",
                    sex="F", age_years=70, uid_seed="ct")
    return folder


@pytest.mark.parametrize("ts", LOSSLESS, ids=lambda ts: ts.keyword)
def test_a_ct_series_in_a_lossless_transfer_syntax_gives_the_same_hu_volume(ct_folder, tmp_path, ts):
    from rtsa.io.ct import read_ct_series

    ref = read_ct_series(ct_folder)
    for f in sorted(ct_folder.iterdir()):
        reencode(f, tmp_path / "ct" / f.name, ts)
    got = read_ct_series(tmp_path / "ct")
    assert np.array_equal(got.hu, ref.hu) and np.array_equal(got.affine, ref.affine)
    assert (got.pixel_mm, got.slice_mm, got.patient_id) == (ref.pixel_mm, ref.slice_mm, ref.patient_id)


def _scout(ct_folder: Path, dst: Path) -> Path:
    """A lateral localizer as exports put beside the series: its own series, one image."""
    ds = pydicom.dcmread(next(iter(sorted(ct_folder.iterdir()))))
    ds.SeriesInstanceUID = generate_uid(entropy_srcs=["scout"])
    ds.SOPInstanceUID = ds.file_meta.MediaStorageSOPInstanceUID = generate_uid(entropy_srcs=["scout image"])
    ds.ImageType = ["ORIGINAL", "PRIMARY", "LOCALIZER"]
    ds.SeriesDescription = "Topogram 0.6 T20s"
    ds.ImageOrientationPatient = [0, 1, 0, 0, 0, -1]
    ds.SeriesNumber = 1
    ds.save_as(dst, enforce_file_format=True)
    return dst


def test_a_ct_folder_with_a_scout_reads_the_series_and_logs_the_scout(ct_folder, tmp_path, caplog):
    from rtsa.io.ct import read_ct_series

    folder = tmp_path / "ct"
    shutil.copytree(ct_folder, folder)
    _scout(ct_folder, folder / "slice_000.dcm")  # sorts first, as in the export that stopped the run
    with caplog.at_level(logging.INFO, logger="rtsa.io.ct"):
        got = read_ct_series(folder)
    assert np.array_equal(got.hu, read_ct_series(ct_folder).hu)
    assert "Topogram 0.6 T20s' (1 image) skipped: a localizer (ImageType LOCALIZER)" in caplog.text


def test_a_single_image_or_a_non_axial_series_is_skipped(ct_folder, tmp_path, caplog):
    from rtsa.io.ct import read_ct_series

    folder = tmp_path / "ct"
    shutil.copytree(ct_folder, folder)
    scout = _scout(ct_folder, folder / "0_single.dcm")
    ds = pydicom.dcmread(scout)
    ds.ImageType = ["ORIGINAL", "PRIMARY", "AXIAL"]
    ds.save_as(scout)
    for k in range(3):  # a coronal reformat of three images
        ds.SeriesInstanceUID = generate_uid(entropy_srcs=["coronal"])
        ds.SeriesDescription = "Cor MPR"
        ds.ImageOrientationPatient = [1, 0, 0, 0, 0, -1]
        ds.ImagePositionPatient = [0, k * 2.0, 0]
        ds.SOPInstanceUID = generate_uid(entropy_srcs=["coronal", str(k)])
        ds.save_as(folder / f"1_cor{k}.dcm")
    with caplog.at_level(logging.INFO, logger="rtsa.io.ct"):
        got = read_ct_series(folder)
    assert np.array_equal(got.hu, read_ct_series(ct_folder).hu)
    assert "skipped: a single image" in caplog.text and "'Cor MPR' (3 images) skipped: not axial" in caplog.text


@pytest.fixture()
def two_series(tmp_path):
    """A folder with a 1.5 mm series (16 slices) and a 3 mm series (8 slices) of the same ball."""
    folder = tmp_path / "ct"
    thin = _series(folder, _ball(), description="Schulter 1.5 B60s", seed="thin", prefix="a")
    thick = _series(folder, _ball()[::2], slice_mm=3.0, description="Schulter 3.0 B30s", seed="thick", prefix="b")
    return folder, thin, thick


def test_the_axial_series_with_the_most_slices_is_read(two_series, caplog):
    from rtsa.io.ct import read_ct_series

    folder, thin, thick = two_series
    with caplog.at_level(logging.INFO, logger="rtsa.io.ct"):
        got = read_ct_series(folder)
    assert got.hu.shape[0] == 16 and got.slice_mm == pytest.approx(1.5)
    assert f"{thick} 'Schulter 3.0 B30s' (8 images) skipped: fewer slices than the series used" in caplog.text


@pytest.mark.parametrize("how", ["uid", "description"])
def test_the_sheet_names_the_series_to_read(two_series, how):
    from rtsa.io.ct import read_ct_series

    folder, thin, thick = two_series
    got = read_ct_series(folder, series=thick if how == "uid" else "schulter 3.0 b30s")
    assert got.hu.shape[0] == 8 and got.slice_mm == pytest.approx(3.0)


def test_an_unknown_series_name_lists_the_series_present(two_series):
    from rtsa.io.ct import read_ct_series

    folder, thin, thick = two_series
    with pytest.raises(InputDataError, match=str(folder)) as err:
        read_ct_series(folder, series="Schulter 2.0")
    msg = str(err.value)
    assert "no series 'Schulter 2.0'" in msg and "ct_series" in msg
    assert f"{thin} 'Schulter 1.5 B60s' (16 images)" in msg and f"{thick} 'Schulter 3.0 B30s' (8 images)" in msg


def test_two_axial_series_of_as_many_slices_are_an_error_naming_the_column(tmp_path):
    from rtsa.io.ct import read_ct_series

    folder = tmp_path / "ct"
    a = _series(folder, _ball(), description="Schulter B60s", seed="a", prefix="a")
    b = _series(folder, _ball(), description="Schulter B30s", seed="b", prefix="b")
    with pytest.raises(InputDataError, match=str(folder)) as err:
        read_ct_series(folder)
    msg = str(err.value)
    assert "2 axial series with 16 slices each" in msg and a in msg and b in msg and "ct_series column" in msg


def test_the_sheets_ct_series_reaches_the_ct_reader(two_series, tmp_path):
    """shoulders.tsv's optional ct_series column -> read_shoulder_sheet -> load_humerus."""
    from rtsa.geometry.columns import SHEET_COLUMNS
    from rtsa.geometry.pipeline import ct_series_of, load_humerus, read_shoulder_sheet

    folder, thin, thick = two_series
    row = _shoulder_row() | {"ct_series": "Schulter 3.0 B30s"}
    pd.DataFrame([row, _shoulder_row("G02")])[SHEET_COLUMNS + ["ct_series"]].to_csv(tmp_path / "s.tsv", sep="\t",
                                                                                     index=False)
    sheet = read_shoulder_sheet(tmp_path / "s.tsv")
    assert [ct_series_of(r) for r in sheet.to_dict("records")] == ["Schulter 3.0 B30s", ""]
    only_thick = tmp_path / "thick"
    only_thick.mkdir()
    for f in folder.glob("b_*"):
        shutil.copy(f, only_thick / f.name)
    named = load_humerus(folder, threshold_hu=400.0, n_nodes=None, stl_orientation="rotate",
                         ct_series=ct_series_of(sheet.iloc[0]))
    assert np.array_equal(named.vertices, load_humerus(only_thick, threshold_hu=400.0, n_nodes=None,
                                                       stl_orientation="rotate").vertices)


# ------------------------------------------------------------------------------ sheets
RADIOGRAPH_ROWS = [
    {"image_id": "R001", "patient_id": "P001", "sex": "F", "age": 71, "height_cm": 165, "weight_kg": 70.5,
     "file": "dicom/R001.dcm", "exclude": "no", "exclusion_reason": ""},
    {"image_id": "R002", "patient_id": "12,5", "sex": "m", "age": 82, "height_cm": 178.5, "weight_kg": "",
     "file": "dicom/2,5 mm/R002.dcm", "exclude": "yes", "exclusion_reason": "Rotation; 2,5 cm, Kopfhöhe"},
    {"image_id": "165", "patient_id": "P003", "sex": "F", "age": 64, "height_cm": 158, "weight_kg": 61.25,
     "file": "dicom/165.dcm", "exclude": "no", "exclusion_reason": ""},
]


def _shoulder_row(sid="G01"):
    return {"shoulder_id": sid, "patient_id": "GP01", "side": "R", "sex": "F", "age_years": 63, "height_cm": 172,
            "weight_kg": 67.1, "indication": "CTA", "surgeon": "S1", "glenosphere": "concentric",
            "ct": f"shoulders/{sid}/ct", "preop_radiograph": f"shoulders/{sid}/preop.dcm",
            "postop_radiograph": f"shoulders/{sid}/postop.dcm", "preop_segmentation": f"shoulders/{sid}/preop.csv",
            "postop_segmentation": f"shoulders/{sid}/postop.csv", "bmi_kg_m2": 22.68}


def _decimal_comma(df):
    return df.apply(lambda col: col.map(lambda v: str(v).replace(".", ",") if isinstance(v, float) else v))


def _xlsx(path, df, *, sheets=("radiographs",), trailing_empty_rows=0):
    import openpyxl

    wb = openpyxl.Workbook()
    wb.remove(wb.active)
    for name in sheets:
        ws = wb.create_sheet(name)
        if name in ("radiographs", "shoulders"):
            ws.append(list(df.columns))
            for row in df.itertuples(index=False):
                # numbers as Excel numbers (an id typed as 165 too), empty cells empty
                ws.append([None if v == "" else int(v) if isinstance(v, str) and v.isdigit() else v for v in row])
            for _ in range(trailing_empty_rows):
                ws.append([None] * len(df.columns))
        else:
            ws.append(["notes"])
    wb.save(path)
    return path


SHEET_VARIANTS = {  # name -> writer of the variant (path stem, frame) -> path
    "tsv_bom_crlf": lambda p, df: _text(p.with_suffix(".tsv"), df.to_csv(sep="\t", index=False), "utf-8-sig", "\r\n"),
    "csv_comma": lambda p, df: _text(p.with_suffix(".csv"), df.to_csv(index=False), "utf-8", "\n"),
    "csv_semicolon_decimal_comma": lambda p, df: _text(p.with_suffix(".csv"),
                                                       _decimal_comma(df).to_csv(sep=";", index=False), "cp1252",
                                                       "\r\n"),
    "csv_semicolon_sep_line": lambda p, df: _text(p.with_suffix(".csv"),
                                                  "sep=;\n" + _decimal_comma(df).to_csv(sep=";", index=False),
                                                  "utf-8-sig", "\r\n"),
    "xlsx": lambda p, df: _xlsx(p.with_suffix(".xlsx"), df, trailing_empty_rows=2),
    "xlsx_second_worksheet": lambda p, df: _xlsx(p.with_suffix(".xlsx"), df, sheets=("Notes", "radiographs",
                                                                                       "shoulders")),
    "xlsx_named_tsv": lambda p, df: _xlsx(p.with_suffix(".tsv"), df),
}


def _text(path, text, encoding, newline):
    path.write_bytes(text.replace("\r\n", "\n").replace("\n", newline).encode(encoding))
    return path


@pytest.mark.parametrize("variant", sorted(SHEET_VARIANTS))
def test_a_radiograph_sheet_as_a_spreadsheet_writes_it_is_the_same_sheet(tmp_path, variant):
    from rtsa.io.sheets import read_radiograph_sheet

    df = pd.DataFrame(RADIOGRAPH_ROWS)
    ref = read_radiograph_sheet(_text(tmp_path / "ref.tsv", df.to_csv(sep="\t", index=False), "utf-8", "\n"))
    (tmp_path / "v").mkdir()
    got = read_radiograph_sheet(SHEET_VARIANTS[variant](tmp_path / "v" / "radiographs", df))
    pd.testing.assert_frame_equal(got, ref)
    assert list(ref["patient_id"]) == ["P001", "12,5", "P003"]  # a text cell like a decimal comma is kept
    assert ref["file"].iloc[1] == "dicom/2,5 mm/R002.dcm" and ref["image_id"].iloc[2] == "165"


@pytest.mark.parametrize("variant", ["csv_semicolon_decimal_comma", "xlsx_second_worksheet", "csv_comma"])
def test_a_shoulder_sheet_as_a_spreadsheet_writes_it_is_the_same_sheet(tmp_path, variant):
    from rtsa.geometry.pipeline import read_shoulder_sheet

    df = pd.DataFrame([_shoulder_row("G01"), _shoulder_row("G02") | {"weight_kg": 80, "bmi_kg_m2": ""}])
    ref = read_shoulder_sheet(_text(tmp_path / "ref.tsv", df.to_csv(sep="\t", index=False), "utf-8", "\n"))
    (tmp_path / "v").mkdir()
    got = read_shoulder_sheet(SHEET_VARIANTS[variant](tmp_path / "v" / "shoulders", df))
    pd.testing.assert_frame_equal(got, ref)
    assert list(ref["weight_kg"]) == [67.1, 80.0]


def test_a_sheet_in_no_known_format_says_which_formats_are_read(tmp_path):
    from rtsa.io.sheets import read_radiograph_sheet

    path = tmp_path / "radiographs.tsv"
    path.write_text("image_id patient_id sex age height_cm weight_kg file\nR001 P001 F 70 165 70 dicom/R001.dcm\n")
    with pytest.raises(InputDataError, match=str(path)) as err:
        read_radiograph_sheet(path)
    msg = str(err.value)
    assert "the header has 1 column after splitting by tab, ';' or ','" in msg
    assert "TSV" in msg and "CSV" in msg and ".xlsx" in msg and "'image_id patient_id sex" in msg
    path.write_bytes(b"\xd0\xcf\x11\xe0" + b"\0" * 60)
    with pytest.raises(InputDataError, match=r"\.xls\), which is not read: save it from Excel as \.xlsx"):
        read_radiograph_sheet(path)


def test_decimal_commas_mixed_with_points_are_an_error_saying_so(tmp_path):
    from rtsa.io.sheets import read_radiograph_sheet

    df = pd.DataFrame(RADIOGRAPH_ROWS)
    df.loc[0, "weight_kg"] = "70,5"
    path = _text(tmp_path / "radiographs.csv", df.to_csv(sep=";", index=False), "utf-8", "\n")
    with pytest.raises(InputDataError, match=r"image_id R001: column weight_kg is not a number: '70,5' \(a decimal comma"):
        read_radiograph_sheet(path)


def test_a_fiji_csv_saved_by_a_spreadsheet_says_what_to_do(tmp_path):
    from rtsa.io.fiji import read_points

    path = tmp_path / "main.csv"
    path.write_text(" ;X;Y;Counter\n1;380,6;150,5;0\n2;399;203;0\n")
    with pytest.raises(InputDataError, match=str(path)) as err:
        read_points(path, "annotation", require_counter=True)
    assert "semicolon-separated" in str(err.value) and "export the points from Fiji again" in str(err.value)
