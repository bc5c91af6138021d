"""OpenSim's StaticOptimization/JointReaction against our solver on a few frames."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import MSK_MODEL as MODEL, ROOT, load_config, msk_trial

CFG = load_config()["msk"]


def test_opensim_static_optimisation_agrees_with_ours(tmp_path):
    from rtsa.msk import opensim_compare as oc
    from rtsa.msk.paths import export_trial
    from rtsa.msk.stage import muscle_parameters, segment_parameters

    geo = export_trial(MODEL, msk_trial("abd01"), x_axis="shoulder_elv",
                       step=1.0, arm_bodies=CFG["arm_bodies"], max_frames=6)   # GCV splines of the states need >= 6 rows
    tab9 = muscle_parameters(MODEL, ROOT / "config" / "muscles.tsv", "model")
    tab10 = segment_parameters(MODEL, ROOT / "config" / "segments.tsv", "model")
    table, s = oc.run_comparison(MODEL, geo, tab9, tab10, "thelen", CFG["muscle_models"], CFG["solver"],
                                 CFG["equilibrium_coordinates"], CFG["arm_bodies"],
                                 convergence=CFG["opensim_comparison"]["convergence_tolerance"], workdir=tmp_path)
    assert s["frames"] == 6 and s["ours_converged"] == 6
    assert s["activation_floor"] == pytest.approx(0.01)
    # the load rises with abduction in both and agrees to a few percent of its peak
    assert table["osim_R_N"].iat[-2] > 2 * table["osim_R_N"].iat[0]
    assert s["R_N_rms_rel_to_peak"] < 0.1 and s["R_N_pearson_r"] > 0.98
    assert s["F_DeltoideusScapula_M_rms_rel_to_peak"] < 0.15
    # OpenSim's floor: no activation below min_control
    assert (table["osim_a:DeltoideusScapula_M"] >= 0.01 - 1e-6).all()
    # JointReaction equals the force equilibrium of the arm from OpenSim's own muscle forces
    theirs, _, _ = oc.run_opensim(MODEL, geo, CFG["equilibrium_coordinates"],
                                  convergence=CFG["opensim_comparison"]["convergence_tolerance"],
                                  workdir=tmp_path / "again")
    F = theirs[[f"F:{m}" for m in geo.muscles]].to_numpy()
    m_arm = geo.model_masses.reindex(CFG["arm_bodies"]).sum()
    R = -(np.einsum("fm,fmk->fk", F, geo.arm_force_dir) + m_arm * geo.gravity_dir)
    assert np.allclose(R, theirs[["Rx_N", "Ry_N", "Rz_N"]].to_numpy(), atol=0.03 * theirs["R_N"].max())
