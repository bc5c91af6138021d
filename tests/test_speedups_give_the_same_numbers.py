"""The speed-ups (docs/performance.md) give the same numbers as the code paths they replace: the IoU of the
overlap fits without shapely's Python wrappers, one CT surface decimated per node count, and the
sensitivity analyses of a shoulder run in one job with the clavicle fit cached.
Oracle: _reference_iou is a frozen copy of the code before the speed-up, kept only to compare with."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import shapely
from conftest import sensitivity_case, synthetic_mesh

from rtsa.geometry import overlap
from rtsa.geometry.mesh import ct_surface, ct_to_mesh, reduced
from rtsa.geometry.pipeline import load_humerus
from rtsa.io.ct import read_ct_series, write_ct_series, write_stl
from rtsa.geometry.fitting import shared_scans
from rtsa.verification.sensitivity import ShoulderInputs, run_analysis


def _reference_iou(mv, x, scale, target):
    """Moving.iou as it was written before, with shapely's public functions."""
    q = scale * mv.centred @ overlap._rot(x[2]).T + x[:2]
    poly = shapely.Polygon(q)
    area = scale * scale * mv.area
    inter = shapely.area(shapely.intersection(poly, target.polygon))
    if target.outside is None:
        union = area + target.area - inter
    else:
        union = area + target.outside_area - shapely.area(shapely.intersection(poly, target.outside))
    return float(inter / union) if union > 0 else 0.0


@pytest.mark.parametrize("masked", [False, True])
def test_iou_is_bit_identical_to_the_shapely_wrappers(masked):
    rng = np.random.default_rng(3)
    t = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    moving = np.c_[30 * np.cos(t), 50 * np.sin(t)] + rng.normal(0, 0.5, (40, 2))
    target = np.c_[28 * np.cos(t[::-1]), 55 * np.sin(t[::-1])]  # clockwise: orientation must not matter
    mask = shapely.Point(0.0, 0.0).buffer(12.0) if masked else None
    mv, tg = overlap.Moving(moving), overlap.Target(target, mask)
    xs = [np.r_[rng.normal(0, 5, 2), rng.uniform(-40, 40)] for _ in range(50)] + [np.array([500.0, 0.0, 0.0])]
    got = [mv.iou(x, s, tg) for x in xs for s in (0.8, 1.0, 1.15)]
    ref = [_reference_iou(mv, x, s, tg) for x in xs for s in (0.8, 1.0, 1.15)]
    assert got == ref  # exactly, not approximately
    assert 0 < max(got) < 1 and min(got) == 0.0  # the far pose does not overlap
    assert overlap._polygon(moving).equals_exact(shapely.Polygon(moving), 0)


def _ellipsoid_ct(folder):
    z, y, x = np.mgrid[:36, :28, :28].astype(float)
    inside = ((x - 14) / 9) ** 2 + ((y - 14) / 8) ** 2 + ((z - 18) / 15) ** 2 <= 1
    hu = np.where(inside, 900.0, -50.0) + np.random.default_rng(1).normal(0, 30, inside.shape)
    write_ct_series(folder, hu, origin=(0.0, 0.0, 0.0), pixel_mm=1.0, slice_mm=1.0, patient_id="P", sex="F",
                    age_years=70, uid_seed="perf")
    return folder


def test_one_surface_decimated_per_node_count_is_the_mesh_of_load_humerus(tmp_path):
    ct_dir = _ellipsoid_ct(tmp_path / "ct")
    ct = read_ct_series(ct_dir)
    surface = ct_surface(ct, 400.0)
    n_full = len(surface.vertices)
    inputs = ShoulderInputs("S", "P", "L", "concentric", None, None, ct=str(ct_dir), threshold_hu=400.0)
    for n in (None, n_full + 10, 1500, 600):
        direct = load_humerus(ct_dir, threshold_hu=400.0, n_nodes=n, stl_orientation="rotate")
        np.testing.assert_array_equal(reduced(surface, n, ct.path).vertices, direct.vertices)
        np.testing.assert_array_equal(ct_to_mesh(ct, 400.0, n).faces, direct.faces)
        shared = inputs.mesh_for(n)
        np.testing.assert_array_equal(shared.vertices, direct.vertices)
        np.testing.assert_array_equal(shared.faces, direct.faces)
    assert len(inputs.mesh_for(600).vertices) < len(inputs.mesh_for(1500).vertices) < n_full
    assert len(surface.vertices) == n_full  # decimating did not change the shared surface


def test_an_stl_is_decimated_as_load_humerus_does(tmp_path):
    path = write_stl(synthetic_mesh(), tmp_path / "h.stl")
    inputs = ShoulderInputs("S", "P", "L", "concentric", None, None, ct=str(path), threshold_hu=400.0)
    for n in (None, 800):
        np.testing.assert_array_equal(inputs.mesh_for(n).vertices,
                                      load_humerus(path, threshold_hu=400.0, n_nodes=n, stl_orientation="rotate").vertices)


@pytest.fixture(scope="module")
def case():
    inputs, base, default, _ = sensitivity_case()
    return inputs, base, default


def test_analyses_sharing_one_cache_give_the_uncached_tables(case):
    inputs, base, default = case
    grids = {"rotation": [6], "magnification": [89, 93], "ratio": [98, 102]}
    plain = {a: run_analysis(inputs, a, v, base, default_result=default, label="A", cache=False)
             for a, v in grids.items()}
    stats = {}
    with shared_scans(stats):
        shared = {a: run_analysis(inputs, a, v, base, default_result=default, label="A", cache=True)
                  for a, v in grids.items()}
    for a in grids:
        pd.testing.assert_frame_equal(shared[a].drop(columns="seconds"), plain[a].drop(columns="seconds"))
    # the clavicle fit with the scanned ratios is made once for rotation and magnification (3 cells),
    # the preoperative scan once for both ratio cells
    assert stats["hits"] >= 3
    with shared_scans() as after:  # the block is closed: a new one starts empty
        assert after == {"hits": 0, "misses": 0}
