"""The peer: OpenSim's own StaticOptimization + JointReaction on the same frames.

Set up quasi-statically (docs/sources.md, "OpenSim model and API"): a states file of the assembled frames of our
geometry export with every speed zero, so the target accelerations are zero; convergence
tolerance 1e-6. The model's CoordinateActuators are removed (our solver has no reserve actuators) and
the coordinates outside the equilibrium set (thorax, elbow, forearm) are locked at each
frame's value, so that their joints hold them - the same as our solver, which leaves those
equations to the joints. (Holding them instead by actuators with a huge optimal force leaves
SO's tiny errors on those actuators as accelerations, and JointReaction then reports
thousands of newtons.) StaticOptimization then uses the
rigid-tendon active fibre force of the model's Millard muscles with the model's min_control
(0.01) floor; JointReaction gives the GlenoHumeral force on the child (humerus) in the child
frame, the frame of our Rx, Ry, Rz.

Our solver is configured as close as its formulations allow: rigid tendon, active force only
(no PEE), the same activation floor, the model's masses and muscle parameters, and the chosen
Hill model's CE curve (the Millard curve is not one of the four).
"""

from __future__ import annotations

import tempfile
import time as _time
from pathlib import Path

import numpy as np
import pandas as pd

from rtsa.msk import osim as mo
from rtsa.msk.io import Geometry, read_mot, write_sto
from rtsa.msk.vocabulary import ACTIVE



def _prepare_model(model_path, equilibrium_coordinates):
    osim = mo._opensim()
    with mo.quiet_opensim():
        model = osim.Model(str(model_path))
    fs = model.getForceSet()
    for i in reversed(range(fs.getSize())):
        if osim.CoordinateActuator.safeDownCast(fs.get(i)) is not None:
            fs.remove(i)
    cs = model.getCoordinateSet()
    for i in range(cs.getSize()):
        c = cs.get(i)
        if c.getName() not in equilibrium_coordinates:
            c.set_locked(True)
    return model


def run_opensim(model_path, geo: Geometry, equilibrium_coordinates, *, convergence: float,
                joint: str = "GlenoHumeral", workdir=None) -> tuple[pd.DataFrame, float, float]:
    """StaticOptimization, then JointReaction with its forces, on the geometry's frames.

    Returns (per-frame table: time, R_N, Rx_N, Ry_N, Rz_N, a:<muscle>, F:<muscle>), the
    (wall, CPU) seconds of the StaticOptimization run and of the JointReaction run."""
    osim = mo._opensim()
    workdir = Path(workdir or tempfile.mkdtemp(prefix="rtsa_osim_"))
    workdir.mkdir(parents=True, exist_ok=True)
    model = _prepare_model(model_path, set(equilibrium_coordinates))
    state = model.initSystem()  # for the state variable names and the states file
    idx = mo.index_model(model, state)
    q = np.column_stack([geo.frames[f"q:{c}"].to_numpy() for c in idx.coordinates])
    time = geo.frames["time"].to_numpy()
    states = workdir / "states.sto"
    _write_full_states(states, model, state, idx, time, q)

    def analyze(name, analysis):
        m = _prepare_model(model_path, set(equilibrium_coordinates))
        m.initSystem()
        tool = osim.AnalyzeTool(m)
        tool.setName(name)
        tool.setStatesFileName(str(states))
        storage = osim.Storage(str(states))
        tool.setStatesStorage(storage)
        tool.setStartTime(float(time[0]))
        tool.setFinalTime(float(time[-1]))
        tool.setResultsDir(str(workdir))
        tool.setSolveForEquilibrium(False)
        analysis.setStartTime(float(time[0]))
        analysis.setEndTime(float(time[-1]))
        analysis.setStepInterval(1)
        m.addAnalysis(analysis)
        tool.setModel(m)
        t0, c0 = _time.perf_counter(), _time.process_time()
        with mo.quiet_opensim():
            tool.run()
        return _time.perf_counter() - t0, _time.process_time() - c0

    so = osim.StaticOptimization()
    so.setName("StaticOptimization")
    so.setUseModelForceSet(True)
    so.setActivationExponent(2)
    so.setConvergenceCriterion(convergence)
    so.setMaxIterations(1000)
    seconds = analyze("quasistatic", so)   # (wall, cpu)
    jr = osim.JointReaction()
    jr.setName("JointReaction")
    names = osim.ArrayStr()
    names.append(joint)
    jr.setJointNames(names)
    on = osim.ArrayStr()
    on.append("child")
    jr.setOnBody(on)
    frame = osim.ArrayStr()
    frame.append("child")
    jr.setInFrame(frame)
    jr.setForcesFileName(str(workdir / "quasistatic_StaticOptimization_force.sto"))
    seconds_jr = analyze("reaction", jr)
    act = _read_sto(workdir / "quasistatic_StaticOptimization_activation.sto")
    force = _read_sto(workdir / "quasistatic_StaticOptimization_force.sto")
    rj = _read_sto(workdir / "reaction_JointReaction_ReactionLoads.sto")
    out = pd.DataFrame({"time": act["time"].to_numpy()})
    pre = next(c for c in rj.columns if c.startswith(f"{joint}_on_") and c.endswith("_fx"))[:-3]
    comps = {c: rj[f"{pre}_f{c.lower()}"].to_numpy() for c in "XYZ"}
    out["Rx_N"], out["Ry_N"], out["Rz_N"] = comps["X"], comps["Y"], comps["Z"]
    out["R_N"] = np.sqrt(out.Rx_N ** 2 + out.Ry_N ** 2 + out.Rz_N ** 2)
    for m in geo.muscles:
        out[f"a:{m}"] = act[m].to_numpy()
        out[f"F:{m}"] = force[m].to_numpy()
    return out, seconds, seconds_jr


def _write_full_states(path, model, state, idx, time, q) -> None:
    """Every state variable of the model per frame: the coordinates (speeds zero) and the
    muscles' default activation and fibre length states (not used by StaticOptimization)."""
    names = model.getStateVariableNames()
    cols = [names.get(i) for i in range(names.getSize())]
    rows = []
    for row in q:
        mo.set_coordinates(model, state, idx, row, assemble=False)
        vals = model.getStateVariableValues(state).to_numpy()
        rows.append(vals)
    data = np.asarray(rows)
    for i, c in enumerate(cols):
        if c.endswith("/speed"):
            data[:, i] = 0.0
    write_sto(path, time, cols, data, name="states", in_degrees=False)


def _read_sto(path) -> pd.DataFrame:
    mot = read_mot(path)
    df = pd.DataFrame(mot.data, columns=mot.columns)
    df.insert(0, "time", mot.time)
    return df


#: the muscle whose force the comparison shows beside the joint load (the middle deltoid, the
#: prime mover of abduction)
COMPARED_MUSCLE = "DeltoideusScapula_M"


def compare(ours: pd.DataFrame, theirs: pd.DataFrame, muscle: str) -> dict:
    """Agreement of |R|, its components and one muscle force over the frames both solved."""
    n = min(len(ours), len(theirs))
    o, t = ours.iloc[:n].reset_index(drop=True), theirs.iloc[:n].reset_index(drop=True)
    out = {"frames": n}
    for col in ("R_N", "Rx_N", "Ry_N", "Rz_N", f"F:{muscle}"):
        d = o[col].to_numpy(float) - t[col].to_numpy(float)
        key = "F_" + muscle if col.startswith("F:") else col
        out[f"{key}_mean_diff"] = float(d.mean())
        out[f"{key}_rms_diff"] = float(np.sqrt(np.mean(d ** 2)))
        out[f"{key}_max_abs_diff"] = float(np.abs(d).max())
        ref = np.abs(t[col].to_numpy(float)).max()
        out[f"{key}_rms_rel_to_peak"] = float(np.sqrt(np.mean(d ** 2)) / ref) if ref > 0 else np.nan
        if np.std(o[col]) > 0 and np.std(t[col]) > 0:
            out[f"{key}_pearson_r"] = float(np.corrcoef(o[col], t[col])[0, 1])
    return out


def run_comparison(model_path, geo: Geometry, tab9_model: pd.DataFrame, tab10_model: pd.DataFrame,
                   model_name: str, constants: dict, solver_cfg: dict, equilibrium_coordinates,
                   arm_bodies, *, convergence: float, workdir=None,
                   muscle: str = COMPARED_MUSCLE) -> tuple[pd.DataFrame, dict]:
    """OpenSim and our solver on the same frames, ours set up like OpenSim's SO.

    ``tab9_model`` / ``tab10_model``: the model's own muscle parameters and masses (the
    ``model`` sources of stage.muscle_parameters / segment_parameters). Returns the per-frame
    table (columns prefixed ``osim_`` and ``ours_``) and the summary row."""
    from rtsa.msk.stage import solve_load

    floor = float(tab9_model["model_min_control"].max())
    cfg = {**solver_cfg, "tendon": "rigid", "passive_fibre": False, "activation_min": floor,
           "reserve_optimal_force_Nm": 0.0}  # OpenSim runs without its CoordinateActuators
    t0, c0 = _time.perf_counter(), _time.process_time()
    ours = solve_load(geo, tab9_model, tab10_model, model_name, constants, cfg,
                      equilibrium_coordinates, arm_bodies, modes=(ACTIVE,))[ACTIVE]
    ours_seconds, ours_cpu = _time.perf_counter() - t0, _time.process_time() - c0
    theirs, so_seconds, jr_seconds = run_opensim(model_path, geo, equilibrium_coordinates,
                                                 convergence=convergence, workdir=workdir)
    o = ours.table
    keep = ["x", "shoulder_elv_deg", "arm_elevation_deg", "cor_displacement_mm"]
    cols = ["R_N", "Rx_N", "Ry_N", "Rz_N", f"F:{muscle}", f"a:{muscle}"]
    table = o[keep].copy()
    table.insert(0, "time", geo.frames["time"].to_numpy())
    for c in cols:
        table[f"ours_{c}"] = o[c].to_numpy()
        table[f"osim_{c}"] = theirs[c].to_numpy()[: len(o)]
    table["ours_converged"] = o["converged"].to_numpy()
    summary = {"trial": geo.frames["trial"].iat[0], "model": model_name,
               "activation_floor": floor, "tendon": "rigid", "passive_fibre": False,
               **compare(o, theirs, muscle),
               "osim_so_ms_per_frame": 1000 * so_seconds[0] / len(o),
               "osim_jr_ms_per_frame": 1000 * jr_seconds[0] / len(o),
               "ours_ms_per_frame": 1000 * ours_seconds / len(o),
               "osim_so_cpu_ms_per_frame": 1000 * so_seconds[1] / len(o),
               "ours_cpu_ms_per_frame": 1000 * ours_cpu / len(o),
               "ours_converged": int(o["converged"].sum())}
    summary["speed_ratio_so_over_ours"] = summary["osim_so_ms_per_frame"] / summary["ours_ms_per_frame"]
    summary["cpu_speed_ratio_so_over_ours"] = (summary["osim_so_cpu_ms_per_frame"]
                                               / summary["ours_cpu_ms_per_frame"])
    return table, summary


def comparison_study(model_path, geometry_files: dict, muscle_table, segment_table, model_name,
                     constants, solver_cfg, equilibrium_coordinates, arm_bodies, *,
                     convergence: float, max_frames: int | None = None, workdir=None):
    """The comparison on several trials: per-trial frame tables and one summary table
    (``convergence``: config msk.opensim_comparison.convergence_tolerance)."""
    from rtsa.msk.io import load_geometry
    from rtsa.msk.stage import muscle_parameters, segment_parameters

    tab9 = muscle_parameters(model_path, muscle_table, "model")
    tab10 = segment_parameters(model_path, segment_table, "model")
    tables, rows = {}, []
    for trial, path in geometry_files.items():
        geo = load_geometry(path)
        if max_frames is not None and geo.n_frames > max_frames:
            geo = subset_frames(geo, np.unique(np.linspace(0, geo.n_frames - 1, max_frames).round().astype(int)))
        wd = None if workdir is None else Path(workdir) / trial
        tables[trial], summary = run_comparison(model_path, geo, tab9, tab10, model_name, constants,
                                                solver_cfg, equilibrium_coordinates, arm_bodies,
                                                convergence=convergence, workdir=wd)
        rows.append(summary)
    return tables, pd.DataFrame(rows)


def subset_frames(geo: Geometry, keep) -> Geometry:
    import dataclasses

    keep = np.asarray(keep)
    return dataclasses.replace(
        geo, frames=geo.frames.iloc[keep].reset_index(drop=True), length=geo.length[keep],
        moment_arm=geo.moment_arm[keep], arm_force_dir=geo.arm_force_dir[keep],
        gravity=geo.gravity[keep], gravity_dir=geo.gravity_dir[keep],
        constraint_jac=geo.constraint_jac[keep])
