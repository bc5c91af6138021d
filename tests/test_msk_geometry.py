"""Muscle geometry export from the OpenSim model (J^T f route) on a few frames."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from conftest import MSK_MODEL as MODEL, msk_trial, project_config

TRIAL = msk_trial("abd01")
ARM_BODIES = project_config()["msk"]["arm_bodies"]


@pytest.fixture(scope="module")
def poser():
    from rtsa.msk.paths import Poser

    return Poser(MODEL, ARM_BODIES)


@pytest.fixture(scope="module")
def geo(poser):
    from rtsa.msk.paths import export_trial

    return export_trial(MODEL, TRIAL, x_axis="shoulder_elv", step=1.0, poser=poser, max_frames=4)


def test_export_shapes_and_grid(geo):
    F, M, U = geo.n_frames, len(geo.muscles), len(geo.coordinates)
    assert (F, M, U) == (4, 33, 17)
    assert geo.moment_arm.shape == (F, U, M) and geo.gravity.shape == (F, U, len(geo.bodies))
    # grid values are whole degrees of shoulder_elv and the assembled pose reproduces them
    x = geo.frames["x"].to_numpy()
    assert np.allclose(x, np.round(x))
    assert np.allclose(geo.frames["shoulder_elv_deg"], x, atol=0.05)
    assert (geo.frames["assembly_change"] < 1e-3).all()
    # arm elevation (vertical vs GH centre -> hand) exceeds shoulder_elv at the top (docs/sources.md, "OpenSim model and API")
    assert geo.frames["arm_elevation_deg"].iat[-1] > geo.frames["shoulder_elv_deg"].iat[-1] + 30


def test_gravity_equals_inverse_dynamics(poser, geo):
    import opensim as osim

    m, s = poser.model, poser.state
    q = np.array([geo.frames[f"q:{c}"].iat[2] for c in geo.coordinates])
    fs = m.getForceSet()
    try:
        for i in range(fs.getSize()):
            fs.get(i).setAppliesForce(s, False)
        poser.pose(q, assemble=False)
        m.realizeAcceleration(s)
        tau = osim.InverseDynamicsSolver(m).solve(s, osim.Vector(s.getNU(), 0.0)).to_numpy()
    finally:
        for i in range(fs.getSize()):
            fs.get(i).setAppliesForce(s, True)
    grav = geo.gravity[2] @ geo.model_masses.reindex(geo.bodies).to_numpy()
    assert np.allclose(tau, -grav, atol=1e-6 * np.abs(tau).max())


def test_moment_arms_are_the_generalised_forces_opensim_applies(poser, geo):
    """Tension of one muscle alone: OpenSim's inverse dynamics changes by -R * tension on
    every coordinate, girdle ones included (the J^T f moment arms are exact there)."""
    import opensim as osim

    m, s = poser.model, poser.state
    q = np.array([geo.frames[f"q:{c}"].iat[3] for c in geo.coordinates])
    j = geo.muscles.index("TrapeziusScapula_S")
    fs = m.getForceSet()
    muscle = m.getMuscles().get(j)
    try:
        for i in range(fs.getSize()):
            fs.get(i).setAppliesForce(s, False)
        poser.pose(q, assemble=False)
        m.realizeAcceleration(s)
        ids = osim.InverseDynamicsSolver(m)
        zero = osim.Vector(s.getNU(), 0.0)
        tau0 = ids.solve(s, zero).to_numpy()
        muscle.setAppliesForce(s, True)
        muscle.setActivation(s, 0.5)
        m.equilibrateMuscles(s)
        m.realizeAcceleration(s)
        tension = muscle.getActuation(s)
        tau1 = ids.solve(s, zero).to_numpy()
    finally:
        for i in range(fs.getSize()):
            fs.get(i).setAppliesForce(s, True)
    assert tension > 1.0
    expected = -geo.moment_arm[3][:, j] * tension
    assert np.allclose(tau1 - tau0, expected, atol=1e-6 * tension)
    # it acts on the scapula and clavicle coordinates, not on the elbow
    k = geo.coordinates.index("scapula_elevation")
    assert abs(geo.moment_arm[3][k, j]) > 1e-3
    assert geo.moment_arm[3][geo.coordinates.index("elbow_flexion"), j] == 0


def test_glenohumeral_moment_arm_matches_compute_moment_arm(poser, geo):
    q = np.array([geo.frames[f"q:{c}"].iat[1] for c in geo.coordinates])
    poser.pose(q, assemble=False)
    coord = poser.model.getCoordinateSet().get("shoulder_elv")
    k = geo.coordinates.index("shoulder_elv")
    for name in ("DeltoideusScapula_M", "DeltoideusClavicle_A", "TeresMajor", "BIC_long"):
        j = geo.muscles.index(name)
        ma = poser.muscle_obj[j].computeMomentArm(poser.state, coord)
        assert geo.moment_arm[1][k, j] == pytest.approx(ma, abs=1e-6)
    # middle deltoid abducts: positive moment arm on shoulder_elv
    assert geo.moment_arm[1][k, geo.muscles.index("DeltoideusScapula_M")] > 0.005


def test_geometry_file_round_trip(geo, tmp_path):
    from rtsa.msk.io import load_geometry, save_geometry

    save_geometry(geo, tmp_path / "g.parquet")
    back = load_geometry(tmp_path / "g.parquet")
    assert back.muscles == geo.muscles and back.coordinates == geo.coordinates
    for name in ("length", "moment_arm", "arm_force_dir", "gravity", "gravity_dir", "constraint_jac"):
        assert np.array_equal(getattr(back, name), getattr(geo, name)), name
    assert back.frames["state"].iat[0] == "anatomical" and back.frames["trial"].iat[0] == "abd01"


def test_model_state_edits_are_applied_before_initialisation():
    import opensim as osim

    from rtsa.msk import states
    from rtsa.msk.paths import export_state_trial

    @states.edit("_test_no_gravity")
    def _no_gravity(model):
        model.setGravity(osim.Vec3(0, 0, 0))

    try:
        st = states.ModelState.from_config("weightless", {"weightless": [{"type": "_test_no_gravity"}]})
        geo = export_state_trial(MODEL, st, TRIAL, x_axis="shoulder_elv", step=1.0, arm_bodies=ARM_BODIES,
                                 max_frames=2)
        assert geo.frames["state"].iat[0] == "weightless"
        assert np.all(geo.gravity == 0)
        assert np.abs(geo.moment_arm).max() > 0.01
    finally:
        states.EDITS.pop("_test_no_gravity", None)
    with pytest.raises(ValueError, match="unknown edit type"):
        states.ModelState.from_config("x", {"x": [{"type": "no_such_edit"}]})


def test_select_frames_first_crossing_on_the_way_up():
    from rtsa.msk.paths import select_frames

    t = np.linspace(0, 10, 1001)
    x = 10 + 80 * np.sin(np.pi * t / 10)  # up to 90 then down again
    times, grid = select_frames(t, x, step=5.0)
    assert grid[0] == 10 and grid[-1] == 90
    assert np.all(times <= 5.0 + 1e-9)  # raising phase only
    assert np.allclose(np.interp(times, t, x), grid, atol=0.05)


def test_missing_inputs_are_named_with_their_source(tmp_path):
    from rtsa.msk.io import check_msk_inputs

    problems = check_msk_inputs(tmp_path / "model.osim", {"abd01": tmp_path / "abd01_IK.mot"})
    text = "\n".join(problems)
    assert "model.osim is missing" in text and "abd01" in text
    assert "thoracoscapular" in text and "CC BY 4.0" in text
    assert check_msk_inputs(Path(__file__), {}) == []


def test_arm_elevation_is_the_thesis_angle_arm_horizontal_at_90(poser):
    """The thesis's elevation angle (4.3, Tab. 8): the frame exported at 90 deg of arm_elevation
    has the line from the GH centre to the hand's centre of mass horizontal (perpendicular to
    gravity), and 30 / 60 deg lie that far from the downward vertical; shoulder_elv is then
    only ~60-65 deg (docs/sources.md, "OpenSim model and API")."""
    from rtsa.msk.paths import export_trial

    geo = export_trial(MODEL, TRIAL, x_axis="arm_elevation", step=1.0, at=[30.0, 60.0, 90.0], poser=poser)
    assert list(geo.frames["x_axis"]) == ["arm_elevation"] * 3
    q_cols = [f"q:{c}" for c in geo.coordinates]
    g = poser.gvec / np.linalg.norm(poser.gvec)
    for (_, row), target in zip(geo.frames.iterrows(), (30.0, 60.0, 90.0)):
        poser.pose(row[q_cols].to_numpy(float), assemble=False)
        s = poser.state
        cor = np.array(poser.cor_frame.getPositionInGround(s).to_numpy())
        hand = np.array(poser.hand.findStationLocationInGround(s, poser.hand.getMassCenter()).to_numpy())
        arm = (hand - cor) / np.linalg.norm(hand - cor)
        assert np.degrees(np.arccos(arm @ g)) == pytest.approx(target, abs=0.05)
        assert row["arm_elevation_deg"] == pytest.approx(target, abs=0.05)
        if target == 90.0:
            assert abs(arm @ g) < 1e-3                 # the arm horizontal
            assert 55.0 < row["shoulder_elv_deg"] < 70.0


def test_precomputed_x_gives_the_same_geometry(poser):
    """export_at_angles hands export_trial the x axis it computed on the same poser and trial (the
    grid jobs pose each trial once instead of twice): the geometry is the same, bit for bit; an x
    of the wrong length is refused."""
    from rtsa.msk import osim as mo
    from rtsa.msk.paths import export_trial, x_values
    from rtsa.msk.io import read_mot

    kw = dict(x_axis="arm_elevation", step=1.0, at=[30.0, 60.0], poser=poser)
    fresh = export_trial(MODEL, TRIAL, **kw)
    x = x_values(poser, mo.coordinate_values(read_mot(TRIAL), poser.idx), "arm_elevation")
    shared = export_trial(MODEL, TRIAL, x=x, **kw)
    assert fresh.frames.equals(shared.frames)
    for k in ("length", "moment_arm", "arm_force_dir", "gravity", "gravity_dir", "constraint_jac"):
        assert np.array_equal(getattr(fresh, k), getattr(shared, k)), k
    with pytest.raises(ValueError, match="frames"):
        export_trial(MODEL, TRIAL, x=x[:-1], **kw)
