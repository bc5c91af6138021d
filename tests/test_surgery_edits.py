"""The RTSA model edits on the real OpenSim model (a few frames of one abduction trial)."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import MSK_MODEL, msk_trial, project_config

MODEL = MSK_MODEL
TRIAL = msk_trial("abd01")
ANGLES = [20.0, 30.0, 60.0, 90.0]  # abd01's raising phase starts at 19 deg of shoulder_elv


def _geometry(edits, state_apply=None):
    from rtsa.surgery import register_edits
    from rtsa.msk.paths import Poser, export_trial
    from rtsa.msk.states import ModelState

    register_edits()  # the msk stage applies the edits its caller registered
    state = ModelState("test", list(edits))
    if state_apply is not None:
        state.apply = state_apply
    poser = Poser(MODEL, project_config()["msk"]["arm_bodies"], model_state=state)
    return export_trial(MODEL, TRIAL, x_axis="shoulder_elv", step=1.0, at=ANGLES, poser=poser), poser


@pytest.fixture(scope="module")
def anatomical():
    return _geometry([])[0]


FIELDS = ("length", "moment_arm", "arm_force_dir", "gravity", "gravity_dir", "constraint_jac")
DELTOIDS = ["DeltoideusClavicle_A", "DeltoideusScapula_M", "DeltoideusScapula_P"]


def test_zero_displacement_reproduces_the_anatomical_geometry_exactly(anatomical):
    from rtsa.surgery.edits import rtsa_edits

    geo, _ = _geometry(rtsa_edits(0.0, 0.0, 0.0, 0.0, remove=()))
    assert geo.muscles == anatomical.muscles
    for f in FIELDS:
        np.testing.assert_array_equal(getattr(geo, f), getattr(anatomical, f), err_msg=f)
    for c in ("cor_x_m", "cor_y_m", "cor_z_m", "shoulder_elv_deg"):
        np.testing.assert_array_equal(geo.frames[c], anatomical.frames[c])


def test_pure_prolongation_lengthens_the_deltoid_by_about_the_prolongation_at_neutral(anatomical):
    p = 15.0
    geo, _ = _geometry([{"type": "displace_humerus", "axial_mm": p, "lateral_mm": 0.0}])
    first = 0  # 20 deg: the arm beside the body
    for m in DELTOIDS:
        j = anatomical.muscles.index(m)
        dl = (geo.length[first, j] - anatomical.length[first, j]) * 1000.0
        assert 0.85 * p < dl <= 1.0 * p + 1e-9, (m, dl)
    # muscles that do not reach the humerus or beyond are untouched
    for m in ("TrapeziusScapula_M", "SerratusAnterior_I", "PectoralisMinor", "LevatorScapulae"):
        j = anatomical.muscles.index(m)
        np.testing.assert_array_equal(geo.length[:, j], anatomical.length[:, j])


def test_displacement_equals_moving_the_humerus_relative_to_its_joint_centre(anatomical):
    """Translating every humerus-fixed item by d (the edit) is the same model as translating
    the humerus frame by d relative to the GH child frame - if the edit missed a point, a wrap
    surface, the elbow or a centre of mass, lengths, moment arms or gravity would differ."""
    from rtsa.surgery import edits as re

    d_ax, d_lat = 12.0, -7.0
    geo, poser = _geometry([{"type": "displace_humerus", "axial_mm": d_ax, "lateral_mm": d_lat}])
    d = re.displacement_vector(d_ax, d_lat)

    def by_child_frame(model):
        f = re._joint_frame(model.updJointSet().get("GlenoHumeral"), "child_frame")
        f.set_translation(re._vec3(re._arr(f.get_translation()) - d))

    ref, _ = _geometry([], state_apply=by_child_frame)
    for f in ("length", "moment_arm", "arm_force_dir", "gravity"):
        np.testing.assert_allclose(getattr(geo, f), getattr(ref, f), atol=1e-12, err_msg=f)
    # and it did change the anatomical geometry
    assert np.abs(geo.length - anatomical.length).max() > 5e-3


def test_displace_humerus_moves_every_kind_of_humerus_fixed_item():
    from rtsa.surgery import edits as re
    from rtsa.msk.osim import load_model

    report = {}
    model, state = load_model(MODEL, edit=lambda m: re.displace_humerus(m, axial_mm=10.0, lateral_mm=5.0,
                                                                          report=report))
    assert report["path_points"] >= 20 and report["wrap_objects"] == 3
    assert report["offset_frames"] == 1 and report["mass_center"] == 1
    hum = model.getBodySet().get("humerus")
    base, _ = load_model(MODEL)
    com = np.array(hum.getMassCenter().to_numpy()) - np.array(base.getBodySet().get("humerus").getMassCenter().to_numpy())
    np.testing.assert_allclose(com, [0.0, -0.010, 0.005], atol=1e-15)


def test_cor_shift_moves_the_joint_centre_in_the_scapula_frame(anatomical):
    import opensim as osim

    from rtsa.surgery.edits import rtsa_edits

    med, inf = 19.9, 6.2
    geo, poser = _geometry(rtsa_edits(med, inf, 0.0, 0.0, remove=()))
    # in the pose of the last exported frame, express the COR change in the scapula frame
    s = poser.state
    scap = poser.model.getBodySet().get("scapula")
    R = scap.getTransformInGround(s).R()
    rot = np.column_stack([R.multiply(osim.Vec3(*e)).to_numpy() for e in np.eye(3)])
    dg = geo.frames[["cor_x_m", "cor_y_m", "cor_z_m"]].to_numpy()[-1] - \
        anatomical.frames[["cor_x_m", "cor_y_m", "cor_z_m"]].to_numpy()[-1]
    # the scapula's own pose is the same (same coordinates); the COR moved by (0, -inf, -med) mm in it
    np.testing.assert_allclose(rot.T @ dg * 1000.0, [0.0, -inf, -med], atol=0.05)
    assert np.linalg.norm(dg) * 1000 == pytest.approx(np.hypot(med, inf), abs=0.05)


def test_remove_muscles_leaves_the_other_paths_alone(anatomical):
    removed = project_config()["surgery"]["removed_muscles"]
    geo, _ = _geometry([{"type": "remove_muscles", "muscles": list(removed)}])
    assert set(anatomical.muscles) - set(geo.muscles) == set(removed)
    for j, m in enumerate(geo.muscles):
        k = anatomical.muscles.index(m)
        np.testing.assert_array_equal(geo.length[:, j], anatomical.length[:, k])
        np.testing.assert_array_equal(geo.moment_arm[:, :, j], anatomical.moment_arm[:, :, k])
    with pytest.raises(ValueError, match="no muscle"):
        _geometry([{"type": "remove_muscles", "muscles": ["NotAMuscle"]}])


def test_export_at_angles_clamps_within_tolerance_only():
    from rtsa.errors import InputDataError
    from rtsa.msk.states import ModelState
    from rtsa.surgery.loads import export_at_angles

    flx = msk_trial("flx01")
    geo = export_at_angles(MODEL, ModelState("anatomical", []), flx, x_axis="shoulder_elv", angles=[90, 30],
                           tolerance=2.0, arm_bodies=["humerus", "ulna", "radius", "hand"])
    assert geo.frames["target_x"].tolist() == [30.0, 90.0]
    assert geo.frames["x"].iat[0] == pytest.approx(30.0)
    assert 88.0 < geo.frames["x"].iat[1] < 90.0  # flx01 peaks just below 90 deg
    with pytest.raises(InputDataError, match="outside the raising phase"):
        export_at_angles(MODEL, ModelState("anatomical", []), flx, x_axis="shoulder_elv", angles=[120],
                         tolerance=2.0, arm_bodies=["humerus", "ulna", "radius", "hand"])


def test_rtsa_medialisation_raises_the_middle_deltoid_elevation_moment_arm(anatomical):
    """The Grammont principle: medialising and lowering the COR lengthens the deltoid's lever
    for elevation (thesis numbers: 19.9 mm medial, 6.2 mm inferior, 15.2 / 11.8 mm humerus)."""
    from rtsa.surgery.edits import rtsa_edits

    geo, _ = _geometry(rtsa_edits(19.9, 6.2, 15.2, 11.8, remove=()))
    k = anatomical.coordinates.index("shoulder_elv")
    j = anatomical.muscles.index("DeltoideusScapula_M")
    at60 = ANGLES.index(60.0)
    before, after = anatomical.moment_arm[at60, k, j], geo.moment_arm[at60, k, j]
    assert before > 0.02 and after > before + 0.01, (before, after)
