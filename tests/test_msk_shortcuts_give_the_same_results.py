"""The shortcuts of the msk and surgery jobs give what the plain routes give, exactly: geometry files
written and read through Arrow, the model parsed once per process, the pose with looked-up
coordinates, the x axis without the unused measures (docs/performance.md, "msk and surgery jobs")."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from conftest import MSK_MODEL as MODEL, msk_trial, project_config

ARM_BODIES = project_config()["msk"]["arm_bodies"]


def _geometry(frames: int = 4, nan: bool = False):
    from rtsa.msk.io import Geometry

    rng = np.random.default_rng(7)
    muscles, coords, bodies = ["m_a", "m_b", "m_c"], ["q1", "q2"], ["humerus", "hand"]
    F, M, U, B, K = frames, len(muscles), len(coords), len(bodies), 2
    fr = pd.DataFrame({"x": np.arange(F, dtype=float), "time": rng.random(F), "cor_y_m": rng.random(F)})
    fr.insert(0, "x_axis", "arm_elevation")
    fr.insert(0, "state", "grid_p5_l0")
    fr.insert(0, "trial", "abd01")
    length = rng.random((F, M))
    if nan:
        length[1, 2] = np.nan
    mm = pd.DataFrame({"muscle": muscles, "f_max_N": [100.0, 250.5, 80.0], "l_opt_m": [0.1, 0.12, 0.09],
                       "l_slack_m": [0.05, 0.2, 0.07], "pennation_deg": [0.0, 5.0, 12.5],
                       "min_control": [0.0, 0.01, 0.0]}).set_index("muscle", drop=False)
    return Geometry(frames=fr, muscles=muscles, coordinates=coords, bodies=bodies, length=length,
                    moment_arm=rng.normal(size=(F, U, M)), arm_force_dir=rng.normal(size=(F, M, 3)),
                    gravity=rng.normal(size=(F, U, B)), gravity_dir=rng.normal(size=(F, 3)),
                    constraint_jac=rng.normal(size=(F, K, U)), model_muscles=mm,
                    model_masses=pd.Series({"humerus": 2.0, "hand": 0.5}))


def _plain_table(geo):
    """The table as save_geometry built it before: one DataFrame of every column, from_pandas."""
    import pyarrow as pa

    from rtsa.msk.io import _geometry_columns

    cols = {c: geo.frames[c].to_numpy() for c in geo.frames.columns} | _geometry_columns(geo)
    return pa.Table.from_pandas(pd.DataFrame(cols), preserve_index=False)


@pytest.mark.parametrize("nan", [False, True])
def test_saved_table_is_the_from_pandas_table(tmp_path, nan):
    import pyarrow.parquet as pq

    from rtsa.msk.io import save_geometry

    geo = _geometry(nan=nan)
    save_geometry(geo, tmp_path / "g.parquet")
    got = pq.read_table(tmp_path / "g.parquet")
    want = _plain_table(geo)
    rtsa_keys = {k for k in got.schema.metadata if k.startswith(b"rtsa.")}
    assert rtsa_keys == {b"rtsa.model_muscles", b"rtsa.model_masses", b"rtsa.coordinates", b"rtsa.muscles",
                         b"rtsa.bodies"}
    got = got.replace_schema_metadata({k: v for k, v in got.schema.metadata.items() if k not in rtsa_keys})
    assert got.equals(want, check_metadata=True)  # schema, pandas metadata and values; NaN as null
    assert got.column("L|m_c").null_count == int(nan)


@pytest.mark.parametrize("nan", [False, True])
def test_loaded_geometry_is_the_saved_one(tmp_path, nan):
    from rtsa.msk.io import load_geometry, save_geometry

    geo = _geometry(nan=nan)
    save_geometry(geo, tmp_path / "g.parquet")
    back = load_geometry(tmp_path / "g.parquet")
    pd.testing.assert_frame_equal(back.frames, geo.frames, check_exact=True)
    for k in ("length", "moment_arm", "arm_force_dir", "gravity", "gravity_dir", "constraint_jac"):
        assert np.array_equal(getattr(back, k), getattr(geo, k), equal_nan=True), k
    assert (back.muscles, back.coordinates, back.bodies) == (geo.muscles, geo.coordinates, geo.bodies)
    pd.testing.assert_frame_equal(back.model_muscles, geo.model_muscles, check_exact=True, check_dtype=False)
    assert back.model_masses.to_dict() == geo.model_masses.to_dict()


def test_model_tables_are_parsed_once_and_handed_out_as_copies(tmp_path):
    from rtsa.msk.io import load_geometry, save_geometry

    geo = _geometry()
    for name in ("a", "b"):
        save_geometry(geo, tmp_path / f"{name}.parquet")
    first = load_geometry(tmp_path / "a.parquet")
    first.model_muscles.loc["m_a", "f_max_N"] = -1.0  # a caller changing its table
    second = load_geometry(tmp_path / "b.parquet")
    assert second.model_muscles.loc["m_a", "f_max_N"] == 100.0
    assert second.model_muscles is not first.model_muscles


def test_solver_import_leaves_scipy_optimize_out():
    code = "import sys, rtsa.msk.stage; print('scipy.optimize' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_each_load_is_a_model_of_its_own():
    from rtsa.msk.osim import load_model

    base, _ = load_model(MODEL)
    n = base.getMuscles().getSize()
    edited, _ = load_model(MODEL, edit=lambda m: m.updForceSet().remove(m.updForceSet().getIndex(
        m.getMuscles().get(0).getName())))
    again, _ = load_model(MODEL)
    assert edited.getMuscles().getSize() == n - 1
    assert base.getMuscles().getSize() == again.getMuscles().getSize() == n


def test_pose_and_x_value_match_the_plain_routes():
    from rtsa.msk import osim as mo
    from rtsa.msk.paths import Poser, x_values
    from rtsa.msk.io import read_mot

    poser = Poser(MODEL, ARM_BODIES)
    q = mo.coordinate_values(read_mot(msk_trial("abd01")), poser.idx)[::150]
    for row in q:
        fast = poser.pose(row, assemble=True)
        plain = mo.set_coordinates(poser.model, poser.state, poser.idx, row, assemble=True)  # by name
        assert np.array_equal(fast, plain)
        assert poser.pose(row, assemble=False, read=False) is None
        k = poser.kinematics()
        assert poser.x_value("arm_elevation") == k["arm_elevation_deg"]
        assert poser.x_value("cor_y") == k["cor_y_m"]
        assert not poser.state.getU().to_numpy().any()  # speeds zero
    cor = x_values(poser, q, "cor_displacement")
    assert cor[0] == 0.0 and np.isfinite(cor).all()
    with pytest.raises(ValueError, match="unknown x axis"):
        x_values(poser, q, "hand_height")
