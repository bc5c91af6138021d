"""Muscle paths of a trial from the OpenSim model ("muscle geometry" in the thesis): frame
selection and the per-frame export (the files of rule ``msk_geometry``, results/msk/geometry/).

Per frame and muscle: musculotendon length, the moment arm about every generalised speed
(J^T f: the path's point-force directions mapped through the system Jacobian, i.e. the
generalised force per newton of tension that OpenSim itself applies), and the net force on the
arm (humerus, ulna, radius, hand) per newton of tension, expressed in the humerus frame - the
effective-attachment force direction that the MuscleForceDirection plugin gave the thesis.
Per frame and body: the generalised gravity force per kg of the body (same u space), so that
the solver can use any set of segment masses. The frames are the raising phase of the trial
resampled to a grid of the x axis (elevation or COR displacement).
"""

from __future__ import annotations

import time as _time
from pathlib import Path

import numpy as np
import pandas as pd

from rtsa.errors import InputDataError
from rtsa.msk import osim as mo
from rtsa.msk.io import Geometry, Motion, read_mot
from rtsa.plausibility import check_coordinates
from rtsa.msk.states import ANATOMICAL, ModelState, build_model

def _vec(v) -> np.ndarray:
    return np.asarray(v.to_numpy(), dtype=float)


class Poser:
    """A loaded model with everything needed to evaluate one frame quickly (``arm_bodies``:
    config msk.arm_bodies)."""

    def __init__(self, model_path: str | Path, arm_bodies,
                 joint: str = "GlenoHumeral", hand: str = "hand",
                 model_state: ModelState = ANATOMICAL):
        self.osim = mo._opensim()
        self.path = Path(model_path)
        self.model_state = model_state
        self.model, self.state = build_model(model_path, model_state)
        self.idx = mo.index_model(self.model, self.state)
        missing = [b for b in (*arm_bodies, hand) if b not in self.idx.bodies]
        if missing:
            raise InputDataError(self.path, f"model has no body {missing}")
        js = self.model.getJointSet()
        if not js.contains(joint):
            raise InputDataError(self.path, f"model has no joint {joint!r}")
        self.joint = js.get(joint)
        self.cor_frame = self.joint.getChildFrame()
        self.arm_bodies = list(arm_bodies)
        self.arm_mobod = {self.idx.mobod[b] for b in arm_bodies}
        bs = self.model.getBodySet()
        self.body_obj = {b: bs.get(b) for b in self.idx.bodies}
        self.humerus = bs.get("humerus")
        self.hand = bs.get(hand)
        self.ground = self.model.getGround()
        ms = self.model.getMuscles()
        self.muscle_obj = [ms.get(i) for i in range(ms.getSize())]
        self.paths = [m.getGeometryPath() for m in self.muscle_obj]
        self.matter = self.model.getMatterSubsystem()
        self.gvec = _vec(self.model.getGravity())
        self._J = self.osim.Matrix()
        self._G = self.osim.Matrix()
        # mobilized body index -> a frame whose origin is that body's origin
        self.mobod_body = {self.idx.mobod[b]: self.body_obj[b] for b in self.idx.bodies}
        # per-frame constants, looked up once: the coordinates in u order, the hand's centre of
        # mass (a copy) and the unit vector of gravity
        cs = self.model.getCoordinateSet()
        self.coord_obj = [cs.get(c) for c in self.idx.coordinates]
        self.hand_com = self.osim.Vec3(self.hand.getMassCenter())
        gn = np.linalg.norm(self.gvec)
        self.down = self.gvec / gn if gn > 0 else np.array([0.0, -1.0, 0.0])  # ground y is up

    # -- cheap kinematic measures for the frame selection
    def pose(self, q: np.ndarray, assemble: bool = True, read: bool = True) -> np.ndarray | None:
        """Pose the model at ``q`` (u order); the coordinates after it, or None if not ``read``."""
        return mo.set_coordinates(self.model, self.state, self.idx, q, assemble=assemble,
                                  coords=self.coord_obj, read=read)

    def x_value(self, axis: str) -> float:
        """One measure of :meth:`kinematics` ('arm_elevation' [deg] or 'cor_y' [m]) of the posed
        model, without the others, by the same floating-point operations: ``np.linalg.norm`` of a
        1-D float array is ``np.sqrt(x.dot(x))``, and clipping a float picks one of three values."""
        s = self.state
        cor = _vec(self.cor_frame.getPositionInGround(s))
        if axis == "cor_y":
            return cor[1]
        arm = _vec(self.hand.findStationLocationInGround(s, self.hand_com)) - cor
        cosang = float(arm.dot(self.down) / np.sqrt(arm.dot(arm)))
        return float(np.degrees(np.arccos(min(max(cosang, -1.0), 1.0))))

    def kinematics(self) -> dict:
        s = self.state
        cor = _vec(self.cor_frame.getPositionInGround(s))
        hand = _vec(self.hand.findStationLocationInGround(s, self.hand_com))
        arm = hand - cor
        down = self.down
        cosang = float(np.dot(arm, down) / np.linalg.norm(arm))
        return {
            "arm_elevation_deg": float(np.degrees(np.arccos(np.clip(cosang, -1.0, 1.0)))),
            "cor_x_m": cor[0], "cor_y_m": cor[1], "cor_z_m": cor[2],
        }

    # -- the full per-frame export
    def frame(self) -> dict:
        s = self.state
        osim = self.osim
        U = len(self.idx.coordinates)
        nb = self.idx.n_mobod
        self.matter.calcSystemJacobian(s, self._J)
        J = self._J.to_numpy()  # (6 nb, U): per mobilized body [angular; linear]
        origin = {mb: _vec(body.getPositionInGround(s)) for mb, body in self.mobod_body.items()}
        # rotation ground -> humerus
        R_hg = np.column_stack([
            _vec(self.humerus.getTransformInGround(s).R().multiply(osim.Vec3(*e)))
            for e in np.eye(3)
        ])  # columns: humerus axes in ground, so v_h = R_hg.T @ v_g
        M = len(self.paths)
        length = np.empty(M)
        rec_j, rec_mb, rec_p, rec_d = [], [], [], []
        for j, path in enumerate(self.paths):
            length[j] = path.getLength(s)
            arr = osim.ArrayPointForceDirection()
            path.getPointForceDirections(s, arr)
            for i in range(arr.getSize()):
                pfd = arr.get(i)
                d = pfd.direction().to_numpy() * pfd.scale()
                if not d.any():
                    continue
                frame = pfd.frame()
                rec_j.append(j)
                rec_mb.append(int(frame.getMobilizedBodyIndex()))
                rec_p.append(frame.findStationLocationInGround(s, pfd.point()).to_numpy())
                rec_d.append(d)
        rec_j = np.asarray(rec_j, dtype=int)
        rec_mb = np.asarray(rec_mb, dtype=int)
        d = np.asarray(rec_d).reshape(-1, 3)
        o = np.asarray([origin[mb] for mb in rec_mb]).reshape(-1, 3)
        arm = np.cross(np.asarray(rec_p).reshape(-1, 3) - o, d)
        force = np.zeros((M, nb, 6))
        np.add.at(force, (rec_j, rec_mb), np.hstack([arm, d]))
        arm_dir = np.zeros((M, 3))
        on_arm = np.isin(rec_mb, list(self.arm_mobod))
        np.add.at(arm_dir, rec_j[on_arm], d[on_arm])
        moment_arm = np.einsum("ru,mr->um", J, force.reshape(M, 6 * nb))  # (U, M)
        B = len(self.idx.bodies)
        gforce = np.zeros((B, nb, 6))
        for b, name in enumerate(self.idx.bodies):
            body = self.body_obj[name]
            mb = self.idx.mobod[name]
            p = _vec(body.findStationLocationInGround(s, body.getMassCenter()))
            gforce[b, mb, :3] = np.cross(p - origin[mb], self.gvec)
            gforce[b, mb, 3:] = self.gvec
        gravity = np.einsum("ru,br->ub", J, gforce.reshape(B, 6 * nb))  # (U, B) per kg
        self.matter.calcG(s, self._G)
        G = self._G.to_numpy().reshape(-1, U)
        return {
            "length": length,
            "moment_arm": moment_arm,
            "arm_force_dir": arm_dir @ R_hg,
            "gravity": gravity,
            "gravity_dir": R_hg.T @ self.gvec,
            "G": G,
        }


# --------------------------------------------------------------------------- frames
def x_values(poser: Poser, q: np.ndarray, axis: str) -> np.ndarray:
    """The x axis of every raw frame: 'shoulder_elv' [deg], 'arm_elevation' [deg] or
    'cor_displacement' (vertical COR displacement from the first frame) [mm]."""
    if axis == "shoulder_elv":
        return np.degrees(q[:, poser.idx.coordinates.index("shoulder_elv")])
    if axis not in ("arm_elevation", "cor_displacement"):
        raise ValueError(f"unknown x axis {axis!r}")
    measure = "arm_elevation" if axis == "arm_elevation" else "cor_y"
    vals = []
    for row in q:
        poser.pose(row, assemble=False, read=False)
        vals.append(poser.x_value(measure))
    vals = np.asarray(vals)
    return (vals - vals[0]) * 1000.0 if axis == "cor_displacement" else vals


def select_frames(time: np.ndarray, x: np.ndarray, step: float, at=None,
                  phase: str = "raising") -> tuple[np.ndarray, np.ndarray]:
    """Times at which the raising phase first reaches each grid value of x.

    The raising phase runs from the first sample to the sample of maximum x. The grid is every
    ``step`` from the first multiple of step at or above x[0] to the last at or below max(x),
    or the explicit values ``at``. Returns (times, grid values); linear interpolation in time
    between the two samples around each first crossing."""
    if phase != "raising":
        raise ValueError(f"phase {phase!r}: only 'raising' is implemented")
    end = int(np.argmax(x))
    xs, ts = x[: end + 1], time[: end + 1]
    if at:
        grid = np.asarray(sorted(at), dtype=float)
        outside = grid[(grid < xs[0]) | (grid > xs.max())]
        if outside.size:
            raise ValueError(f"requested x values {outside.tolist()} outside the raising range "
                             f"[{xs[0]:.2f}, {xs.max():.2f}]")
    else:
        lo = np.ceil(xs[0] / step - 1e-9) * step
        hi = np.floor(xs.max() / step + 1e-9) * step
        grid = np.arange(lo, hi + step / 2, step)
    running = np.maximum.accumulate(xs)
    times = np.empty(len(grid))
    for g, v in enumerate(grid):
        i = int(np.searchsorted(running, v, side="left"))
        if i == 0:
            times[g] = ts[0]
            continue
        x0, x1 = running[i - 1], xs[i]
        w = 0.0 if x1 == x0 else (v - x0) / (x1 - x0)
        times[g] = ts[i - 1] + np.clip(w, 0, 1) * (ts[i] - ts[i - 1])
    return times, grid


def interpolate(time: np.ndarray, q: np.ndarray, at: np.ndarray) -> np.ndarray:
    return np.column_stack([np.interp(at, time, q[:, k]) for k in range(q.shape[1])])


# --------------------------------------------------------------------------- export
def export_trial(model_path: str | Path, mot_path: str | Path, *, x_axis: str, step: float,
                 at=None, arm_bodies=None, assemble: bool = True,
                 poser: Poser | None = None, timing: dict | None = None,
                 max_frames: int | None = None, coordinate_margin_deg: float | None = None,
                 x: np.ndarray | None = None, motion: Motion | None = None) -> Geometry:
    """Geometry of one trial on one model state (see the module docstring).

    Without a ``poser`` one is made for ``arm_bodies`` (config msk.arm_bodies), which is then
    required. ``max_frames`` keeps only that many grid values, evenly spread (tests). With
    ``coordinate_margin_deg`` (config plausibility.coordinate_margin_deg) every rotational
    coordinate of the trial must lie within the model's range widened by it, else InputDataError
    naming the file and column (:func:`rtsa.plausibility.check_coordinates`). ``x``: the x axis of
    every raw frame when the caller has computed it on the same ``poser`` and trial
    (:func:`x_values`; ``export_at_angles`` does), so the trial is not posed frame by frame twice.
    ``motion``: the trial as read from ``mot_path`` (:func:`rtsa.msk.io.read_mot`), when the
    caller has read it already (a job exporting one trial on many states reads it once)."""
    if poser is None:
        if arm_bodies is None:
            raise ValueError("export_trial needs arm_bodies (config msk.arm_bodies) or a poser")
        poser = Poser(model_path, arm_bodies)
    if motion is None:
        motion = read_mot(mot_path)
    q_raw = mo.coordinate_values(motion, poser.idx)
    if coordinate_margin_deg is not None:
        cs = poser.model.getCoordinateSet()
        ranges = {cs.get(i).getName(): (cs.get(i).getRangeMin(), cs.get(i).getRangeMax()) for i in range(cs.getSize())}
        check_coordinates(mot_path, poser.idx.coordinates, q_raw, ranges, poser.idx.rotational, coordinate_margin_deg)
    x = x_values(poser, q_raw, x_axis) if x is None else np.asarray(x, dtype=float)
    if len(x) != len(q_raw):
        raise ValueError(f"x has {len(x)} values for the {len(q_raw)} frames of {mot_path}")
    if not np.all(np.isfinite(x)):
        raise InputDataError(mot_path, f"non-finite x axis values ({x_axis})")
    times, grid = select_frames(motion.time, x, step, at)
    if len(grid) < 2 and not at:
        raise InputDataError(mot_path, f"raising phase spans fewer than two grid steps of {x_axis}")
    if max_frames is not None and len(grid) > max_frames:
        keep = np.unique(np.linspace(0, len(grid) - 1, max_frames).round().astype(int))
        times, grid = times[keep], grid[keep]
    q_sel = interpolate(motion.time, q_raw, times)
    # reference for the COR displacement: the trial's first frame
    poser.pose(q_raw[0], assemble=False, read=False)
    cor0 = poser.kinematics()["cor_y_m"]
    rows, parts = [], []
    t0 = _time.perf_counter()
    c0 = _time.process_time()
    for t, v, q in zip(times, grid, q_sel):
        q_asm = poser.pose(q, assemble=assemble)
        k = poser.kinematics()
        part = poser.frame()
        row = {"x": float(v), "time": float(t),
               "shoulder_elv_deg": float(np.degrees(q_asm[poser.idx.coordinates.index("shoulder_elv")])),
               "arm_elevation_deg": k["arm_elevation_deg"],
               "cor_x_m": k["cor_x_m"], "cor_y_m": k["cor_y_m"], "cor_z_m": k["cor_z_m"],
               "cor_displacement_mm": (k["cor_y_m"] - cor0) * 1000.0,
               "assembly_change": float(np.max(np.abs(q_asm - q))),
               "constraint_error_m": float(np.max(np.abs(poser.state.getQErr().to_numpy()), initial=0.0))}
        for c, val in zip(poser.idx.coordinates, q_asm):
            row[f"q:{c}"] = float(val)
        rows.append(row)
        parts.append(part)
    if timing is not None:
        timing["frames"] = len(rows)
        timing["seconds"] = _time.perf_counter() - t0
        timing["cpu_seconds"] = _time.process_time() - c0
    frames = pd.DataFrame(rows)
    frames.insert(0, "x_axis", x_axis)
    frames.insert(0, "state", poser.model_state.name)
    frames.insert(0, "trial", Path(mot_path).name.split("_IK")[0].split(".")[0])
    mm = mo.model_muscle_parameters(poser.model)
    return Geometry(
        frames=frames, muscles=list(poser.idx.muscles), coordinates=list(poser.idx.coordinates),
        bodies=list(poser.idx.bodies),
        length=np.stack([p["length"] for p in parts]),
        moment_arm=np.stack([p["moment_arm"] for p in parts]),
        arm_force_dir=np.stack([p["arm_force_dir"] for p in parts]),
        gravity=np.stack([p["gravity"] for p in parts]),
        gravity_dir=np.stack([p["gravity_dir"] for p in parts]),
        constraint_jac=np.stack([p["G"] for p in parts]),
        model_muscles=mm, model_masses=poser.idx.masses,
    )


def export_state_trial(model_path: str | Path, state: ModelState, mot_path: str | Path, *,
                       x_axis: str, step: float, at=None, arm_bodies,
                       assemble: bool = True, max_frames: int | None = None,
                       timing: dict | None = None, coordinate_margin_deg: float | None = None) -> Geometry:
    """The entry point for every model state (the anatomical one and the RTSA states, rtsa.surgery).

    Builds the model of ``state`` (the model file plus the state's edits, states.py), then
    exports the trial's geometry on it. Write it with ``rtsa.msk.io.save_geometry``; the
    solver reads it back with ``load_geometry`` and never calls OpenSim."""
    poser = Poser(model_path, arm_bodies, model_state=state)
    return export_trial(model_path, mot_path, x_axis=x_axis, step=step, at=at,
                        arm_bodies=arm_bodies, assemble=assemble, poser=poser, timing=timing,
                        max_frames=max_frames, coordinate_margin_deg=coordinate_margin_deg)
