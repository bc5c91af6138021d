"""The speed-ups of the demo generator and the automatic reading (docs/performance.md) give the bytes and
numbers of the code they replace: the CT series written from one encoded slice, the cortical
shell without the distance map, the cut loops followed without networkx's search, the film's
outlines filled in their pixel box and the edge model's blur weights shared between evaluations."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from PIL import Image, ImageDraw
from pydicom.dataset import FileDataset, FileMetaDataset
from pydicom.uid import ExplicitVRLittleEndian, generate_uid
from scipy import ndimage

from rtsa.demo import opensim_anatomy
from rtsa.demo.films import render_outlines
from rtsa.io.ct import CT_SOP_CLASS, read_ct_series, write_ct_series
from rtsa.magnification import autoread


def _reference_ct_series(folder, hu, *, origin, pixel_mm, slice_mm, patient_id, sex, age_years, uid_seed,
                         study_date, manufacturer="SIEMENS", model="SOMATOM Definition"):
    """write_ct_series as it was written before: one pydicom dataset and save_as per slice."""
    folder.mkdir(parents=True, exist_ok=True)

    def _uid(kind):
        return generate_uid(entropy_srcs=[uid_seed, kind])

    study, series, frame = _uid("study"), _uid("series"), _uid("frame")
    stored = np.clip(np.round(hu + 1024.0), 0, 4095).astype(np.uint16)
    for k in range(hu.shape[0]):
        meta = FileMetaDataset()
        meta.MediaStorageSOPClassUID = CT_SOP_CLASS
        uid = _uid(f"slice{k}")
        meta.MediaStorageSOPInstanceUID = uid
        meta.TransferSyntaxUID = ExplicitVRLittleEndian
        path = folder / f"slice_{k + 1:03d}.dcm"
        ds = FileDataset(str(path), {}, file_meta=meta, preamble=b"\0" * 128)
        ds.SOPClassUID, ds.SOPInstanceUID = CT_SOP_CLASS, uid
        ds.StudyInstanceUID, ds.SeriesInstanceUID, ds.FrameOfReferenceUID = study, series, frame
        ds.Modality = "CT"
        ds.Manufacturer, ds.ManufacturerModelName = manufacturer, model
        ds.StudyDate = ds.SeriesDate = study_date.strftime("%Y%m%d")
        ds.PatientID, ds.PatientName, ds.PatientSex = patient_id, f"Anonymous^{patient_id}", sex
        ds.PatientAge = f"{int(age_years):03d}Y"
        ds.BodyPartExamined = "SHOULDER"
        ds.SeriesNumber, ds.InstanceNumber = 1, k + 1
        ds.ImageOrientationPatient = [1, 0, 0, 0, 1, 0]
        z = float(origin[2]) + k * slice_mm
        ds.ImagePositionPatient = [float(origin[0]), float(origin[1]), round(z, 4)]
        ds.SliceLocation = round(z, 4)
        ds.SliceThickness = slice_mm
        ds.PixelSpacing = [pixel_mm, pixel_mm]
        ds.Rows, ds.Columns = stored.shape[1], stored.shape[2]
        ds.SamplesPerPixel, ds.PhotometricInterpretation = 1, "MONOCHROME2"
        ds.BitsAllocated, ds.BitsStored, ds.HighBit, ds.PixelRepresentation = 16, 12, 11, 0
        ds.RescaleIntercept, ds.RescaleSlope, ds.RescaleType = -1024, 1, "HU"
        ds.WindowCenter, ds.WindowWidth = 400, 1800
        ds.PixelData = stored[k].tobytes()
        ds.save_as(path, enforce_file_format=True)


@pytest.mark.parametrize("origin, slice_mm, seed", [((-10.5, 3.25, -20.0), 1.5, "a/b"),  # z -20.0 ... 13.0
                                                    ((0.0, -0.1, -255.123456), 0.7, "x" * 40)])
def test_ct_series_bytes_equal_one_save_as_per_slice(tmp_path, origin, slice_mm, seed):
    import datetime as dt

    hu = np.random.default_rng(1).normal(0, 600, (23, 7, 9))  # 23 slices: UIDs and positions of varying length
    kw = dict(origin=origin, pixel_mm=0.8, slice_mm=slice_mm, patient_id="GP07", sex="F", age_years=70,
              uid_seed=seed, study_date=dt.date(2015, 6, 1))
    _reference_ct_series(tmp_path / "old", hu, **kw)
    write_ct_series(tmp_path / "new", hu, **kw)
    old, new = sorted((tmp_path / "old").iterdir()), sorted((tmp_path / "new").iterdir())
    assert [p.name for p in old] == [p.name for p in new] and len(new) == 23
    lengths = set()
    for a, b in zip(old, new):
        assert a.read_bytes() == b.read_bytes(), b.name
        lengths.add(len(b.read_bytes()))
    if origin[2] == -20.0:  # "-20.0 " and "-9.5": the per-slice elements change length
        assert len(lengths) > 1
    ct = read_ct_series(tmp_path / "new")
    np.testing.assert_allclose(ct.hu, np.clip(np.round(hu + 1024), 0, 4095) - 1024)


def test_cortical_shell_equals_the_distance_transform():
    rng = np.random.default_rng(5)
    for _ in range(60):
        shape = tuple(int(n) for n in rng.integers(3, 22, 3))
        mask = ndimage.gaussian_filter(rng.normal(size=shape), rng.uniform(0.5, 3)) > rng.normal(-0.1, 0.1)
        sampling = (float(rng.choice([1.5, 1.0, rng.uniform(0.3, 3)])), 0.8, float(rng.choice([0.8, rng.uniform(0.3, 3)])))
        dist = float(rng.choice([1.5, 0.8, 2.4, rng.uniform(0.1, 5)]))
        ref = ndimage.distance_transform_edt(mask, sampling=sampling) <= dist
        np.testing.assert_array_equal(opensim_anatomy.near_background(mask, dist, sampling), ref)
    full = np.ones((4, 5, 6), bool)  # no background at all: the transform's own answer
    np.testing.assert_array_equal(opensim_anatomy.near_background(full, 1.5, (1.5, 0.8, 0.8)),
                                  ndimage.distance_transform_edt(full, sampling=(1.5, 0.8, 0.8)) <= 1.5)


def test_cut_loops_are_the_cycles_networkx_finds():
    import networkx as nx

    rng = np.random.default_rng(2)
    for _ in range(40):
        n = int(rng.integers(3, 40))
        nodes = rng.permutation(200)[:n]
        cuts = np.sort(rng.choice(np.arange(1, n), int(rng.integers(0, 3)), replace=False))
        edges = []
        for loop in np.split(nodes, cuts):
            if len(loop) >= 2:
                edges += [(loop[i], loop[(i + 1) % len(loop)]) for i in range(len(loop))]
        if rng.random() < 0.3:  # a path and a branch: networkx's own search
            edges += [(500, 501), (501, 502), (nodes[0], 503)]
        edges = [edges[i] for i in rng.permutation(len(edges))]
        g = nx.DiGraph()
        g.add_edges_from(np.array(edges))
        for comp in nx.weakly_connected_components(g):
            try:
                ref = nx.find_cycle(g.subgraph(comp))
            except nx.NetworkXNoCycle:
                ref = None
            assert opensim_anatomy._loop_edges(g, comp) == ref
    box = trimesh.creation.box((10, 20, 30))
    cap = opensim_anatomy.cut_and_cap(trimesh.creation.icosphere(3, 10.0), [0.3, 0.0, 1.0], [0.0, 0.0, 2.0])
    assert cap.is_watertight and cap.volume > 0 and box.is_watertight


def test_film_outlines_fill_the_pixels_of_a_full_layer():
    rows, cols = 140, 120
    t = np.linspace(0, 2 * np.pi, 50, endpoint=False)
    polys = [np.c_[60 + 40 * np.cos(t), 70 + 55 * np.sin(t)], np.c_[-20 + 50 * np.cos(t), 10 + 30 * np.sin(t)],
             np.array([[10.2, 10.7], [200.0, 30.0], [40.5, 130.5]]), np.array([[500.0, 500.0], [510, 500], [505, 520]])]
    values = [900.0, 700.0, 1800.0, 0.1]
    img = 600.0 + 250 * np.linspace(0, 1, rows)[:, None] + 80 * np.linspace(0, 1, cols)[None, :]
    for poly, val in zip(polys, values):  # the former rendering: one float layer per outline
        layer = Image.new("F", (cols, rows), 0.0)
        ImageDraw.Draw(layer).polygon([tuple(p) for p in poly], fill=float(val))
        img = img + np.asarray(layer)
    img += np.random.default_rng(4).normal(0.0, 30.0, img.shape)
    np.testing.assert_array_equal(render_outlines(rows, cols, polys, np.random.default_rng(4), values), img)


def test_edge_model_with_shared_blur_weights_is_the_model():
    s_grid = np.arange(-8.0, 16.25, 0.5)
    blur = {}
    for q in ([0.0, 1.0, 900.0, 1.0, 700.0, 0.0], [0.3, 1.0, 900.0, 3.0, 650.0, 1.0], [0.3, 1.7, 800.0, 3.0, 650.0, 1.0],
              [0.3, 1.0, 800.0, 2.0, 600.0, 1.0]):
        np.testing.assert_array_equal(autoread._edge_model(s_grid, *q, 150.0, _blur=blur),
                                      autoread._edge_model(s_grid, *q, 150.0))
    assert sorted(k for k in blur if k != "u") == [1.0, 1.7]  # two sigmas: the weights were reused


def test_inside_out_is_the_sign_of_trimeshs_volume():
    meshes = [trimesh.creation.icosphere(2, 12.0), trimesh.creation.box((3, 40, 7)),
              trimesh.creation.cylinder(5.0, 60.0), trimesh.creation.annulus(4.0, 9.0, 20.0)]
    for m in meshes:
        m.apply_translation([100.0, -50.0, 300.0])
        for flip in (False, True):
            mesh = m.copy()
            if flip:
                mesh.invert()
            assert opensim_anatomy._inside_out(mesh) == (mesh.volume < 0) == flip


def test_section_segments_pick_the_crossings_as_the_stable_argsort():
    mesh = trimesh.creation.icosphere(3, 20.0)
    mesh.vertices[:, 2] *= 1.7
    zs = np.linspace(-33.0, 33.0, 57)
    seg, pidx = opensim_anatomy.section_segments(np.asarray(mesh.vertices), np.asarray(mesh.faces), zs)
    # the former selection, on the same crossings
    tri = mesh.vertices[mesh.faces]
    ref = []
    for f, z in zip(*np.nonzero((tri[:, :, 2].min(1)[:, None] <= zs) & (zs < tri[:, :, 2].max(1)[:, None]))):
        pts = []
        for a, b in ((0, 1), (1, 2), (2, 0)):
            za, zb = tri[f, a, 2], tri[f, b, 2]
            if (za <= zs[z]) != (zb <= zs[z]):
                s = (zs[z] - za) / (zb - za)
                pts.append(tri[f, a, :2] + s * (tri[f, b, :2] - tri[f, a, :2]))
        if len(pts) == 2:
            ref.append((z, pts))
    assert len(seg) == len(ref) > 1000
    key = np.lexsort((seg[:, 0, 1], seg[:, 0, 0], pidx))
    ref_sorted = sorted(ref, key=lambda r: (r[0], r[1][0][0], r[1][0][1]))
    np.testing.assert_array_equal(pidx[key], [r[0] for r in ref_sorted])
    np.testing.assert_array_equal(seg[key], np.array([r[1] for r in ref_sorted]))
