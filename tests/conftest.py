"""Shared fixtures and helpers: the project root, the repository config (the single source of every
setting) and objects built from it, a copy of the workflow in
a temporary folder for end-to-end runs (so tests never touch the checkout's results/), the results
tables by their contracts (:func:`table`) and the figures' files (:func:`figure_file`), and the
synthetic data that several test files build (a cohort table, small synthetic shoulders).

Test modules import the helpers with ``from conftest import ...``, never from one another."""

from __future__ import annotations

import copy
import shutil
import subprocess
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd
import pytest
import yaml

if TYPE_CHECKING:
    import trimesh

    from rtsa.geometry.shoulder import GeometrySettings

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))


def load_config() -> dict:
    """config/config.yaml as a dict (read afresh on every call)."""
    return yaml.safe_load((ROOT / "config" / "config.yaml").read_text())


# The third-party OpenSim shoulder model and its trials (config.yaml data.msk), in the repository.
MSK_DIR = ROOT / "data" / "thoracoscapular"
MSK_MODEL = MSK_DIR / "TSM_subject_noWeight.osim"


def msk_trial(trial: str) -> Path:
    """The kinematics (.mot) of one trial of the OpenSim data, e.g. ``msk_trial("abd01")``."""
    return MSK_DIR / "kinematics" / f"{trial}_IK.mot"


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture()
def repo_config() -> dict:
    """A fresh copy of config/config.yaml as a dict."""
    return load_config()


# Observed range of the magnification study (thesis 5.1) [%]: the geometry scan range when
# config geometry.magnification_range_pct is empty and no statistics table is at hand.
PUBLISHED_MAGNIFICATION_RANGE_PCT = (5.74, 20.31)


def project_config() -> dict:
    """A fresh copy of config/config.yaml as a dict (every key the code reads is in it)."""
    return load_config()


def geometry_settings(**override):
    """``GeometrySettings`` of config/config.yaml's ``geometry`` section, built as the geometry
    rule builds them (``settings_from_config``), with ``override`` applied; the empty
    magnification range of the config is :data:`PUBLISHED_MAGNIFICATION_RANGE_PCT` unless given."""
    from rtsa.geometry.pipeline import settings_from_config

    override.setdefault("magnification_range_pct", PUBLISHED_MAGNIFICATION_RANGE_PCT)
    return settings_from_config(project_config()["geometry"], **override)


def geometry_run(root=".", **override):
    """The ``GeometryRun`` of config/config.yaml as the workflow builds it
    (``rtsa.geometry.targets.geometry_run``), its ``geometry`` section with ``override``, the
    sheet's files relative to ``root``."""
    from dataclasses import replace

    from rtsa.geometry import targets

    cfg = project_config()
    cfg["geometry"].update(override)
    return replace(targets.geometry_run(cfg), root=str(root))


def geometry_run_kw() -> dict:
    """``run_shoulder``'s reader arguments as every geometry job passes them from the config."""
    return geometry_run().run_kw()


def spacing_kw(**override) -> dict:
    """``read_radiograph``'s pixel-spacing arguments from config/config.yaml's ``magnification``
    (as the magnification and geometry rules pass them), with ``override``."""
    m = project_config()["magnification"]
    return {"spacing_tag": m["spacing_tag"], "fallback": m["spacing_fallback"],
            "device_correction": m["device_correction"], **override}


def film_spacing(**override) -> dict:
    """``write_radiograph``'s pixel spacings: the device's, as config demo.magnification writes
    them (PixelSpacing 0.136 mm, ImagerPixelSpacing 0.143 mm), with ``override``."""
    d = project_config()["demo"]["magnification"]
    return {"pixel_spacing_mm": d["pixel_spacing_mm"], "imager_pixel_spacing_mm": d["imager_pixel_spacing_mm"],
            **override}


def sphere_method(**override):
    """The ``SphereMethod`` of config/config.yaml's ``geometry`` section (as the method builds it),
    with ``override`` of its fields."""
    from dataclasses import replace

    from rtsa.geometry.shoulder import sphere_method as of_settings

    return replace(of_settings(geometry_settings()), **override)


def readings_kw(**override) -> dict:
    """``cohort_table``'s choice of reading from config/config.yaml's ``magnification`` (readings,
    auto_observer), with ``override``."""
    m = project_config()["magnification"]
    return {"readings": m["readings"], "auto_observer": m["auto_observer"], **override}


#: the fewest points of an implant edge (config magnification.min_points_per_edge)
MIN_EDGE_POINTS = load_config()["magnification"]["min_points_per_edge"]


def measure_study_kw() -> dict:
    """``measure_study``'s keywords as the magnification rule passes them from the config."""
    cfg = project_config()
    m = cfg["magnification"]
    return {**{k: m[k] for k in ("true_diameter_mm", "spacing_tag", "spacing_fallback", "device_correction",
                                 "min_points_per_edge", "max_edge_angle_deg")},
            "plausibility": cfg["plausibility"]}


def solver_options(**override):
    """``SolverOptions`` of config/config.yaml's ``msk.solver`` (as ``solve_load`` builds them)."""
    from rtsa.msk.solver import SolverOptions

    msk = project_config()["msk"]
    kw = {"equilibrium_coordinates": list(msk["equilibrium_coordinates"]), "arm_bodies": list(msk["arm_bodies"])}
    kw.update(override)
    return SolverOptions.from_config(msk["solver"], **kw)


def copy_workflow(dest: Path, config: dict | None = None) -> Path:
    """Copy Snakefile, config/, workflow/ and profiles/ (the workflow profile every run here reads)
    to ``dest``; optionally overwrite the config.

    Relative data paths in the config (e.g. ``data/thoracoscapular``) are made absolute against the
    checkout so that the copy finds the same inputs.
    """
    dest.mkdir(parents=True, exist_ok=True)
    config = copy.deepcopy(load_config() if config is None else config)
    _absolute_data_paths(config.get("data", {}))
    shutil.copy2(ROOT / "Snakefile", dest / "Snakefile")
    for sub in ("config", "workflow", "profiles"):
        shutil.copytree(ROOT / sub, dest / sub, dirs_exist_ok=True)
    (dest / "config" / "config.yaml").write_text(yaml.safe_dump(config, sort_keys=False))
    return dest


def write_config(workdir: Path, config: dict) -> Path:
    """Write ``config`` as the copy's config/config.yaml (data paths made absolute as above)."""
    config = copy.deepcopy(config)
    _absolute_data_paths(config.get("data", {}))
    path = workdir / "config" / "config.yaml"
    path.write_text(yaml.safe_dump(config, sort_keys=False))
    return path


def _absolute_data_paths(node) -> None:
    for key, value in list(node.items()):
        if isinstance(value, dict):
            _absolute_data_paths(value)
        elif isinstance(value, str) and value and not Path(value).is_absolute() and (ROOT / value).exists():
            node[key] = str((ROOT / value).resolve())


def run_snakemake(workdir: Path, *args: str, check: bool = True, quiet: bool = True) -> subprocess.CompletedProcess:
    """Run the pinned snakemake in ``workdir``; on failure show its output in the assertion.

    ``quiet`` appends ``--quiet rules`` (no job details); a dry run whose jobs and wildcards the
    test reads passes ``quiet=False``.
    """
    proc = subprocess.run(
        [SNAKEMAKE, "--cores", "2", *args, *(("--quiet", "rules") if quiet else ())],
        cwd=workdir,
        capture_output=True,
        text=True,
    )
    if check and proc.returncode != 0:
        raise AssertionError(f"snakemake {' '.join(args)} failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}")
    return proc


def table(name: str, root: Path | None = None):
    """A results table's contract (:class:`rtsa.io.Table`) by its name, as the document names it
    (``"msk.SUMMARY"``, ``"verification.SENS_TABLE(analysis=rotation)"``: rtsa.report.tables),
    below ``root`` (a workflow copy) when given: ``table("msk.SUMMARY", wd).read()``."""
    from rtsa.report.tables import resolve

    t = resolve(name)
    return t if root is None else t.under(root)


def round_trip(table, frame: pd.DataFrame, folder: Path) -> pd.DataFrame:
    """``frame`` written through ``table``'s contract into ``folder`` (its wildcards filled in)
    and read back with it: a producer's table checked against its declaration (the columns and
    their order at writing, the dtypes at reading)."""
    t = table.format(**{w: "x" for w in table.wildcards}).under(folder)
    return t.read(t.write(frame))


def as_table(table, frame: pd.DataFrame) -> pd.DataFrame:
    """``frame`` (a test's few columns) made a table of ``table``'s contract: the columns it lacks
    added, blank (text, numbers), 0 (whole numbers) or False, and all in the contract's order."""
    fill = {"int64": 0, "number": 0, "bool": False}
    have = {c: table.declared(c) for c in frame.columns}
    unknown = [c for c, d in have.items() if d is None]
    if unknown:
        raise ValueError(f"{table}: the contract has no column {unknown}")
    out = {}
    for column, dtype in table.dtypes.items():
        mine = [c for c, d in have.items() if d == column]
        if mine:
            out.update({c: frame[c].to_numpy() for c in mine})
        elif "{" not in column and column not in table.optional:
            out[column] = fill.get(dtype, np.nan)
    return pd.DataFrame(out, index=frame.index)


def figure_file(stem: str, fmt: str = "png") -> str:
    """A figure's file as the workflow writes it (rtsa.figures.registry.FIGURES/<stem>.<fmt>)."""
    from rtsa.figures.registry import FIGURES

    return f"{FIGURES}/{stem}.{fmt}"


@pytest.fixture()
def workflow_copy(tmp_path):
    """Factory: ``workflow_copy(config)`` returns a folder holding a runnable copy of the workflow."""

    def make(config: dict | None = None, name: str = "wf") -> Path:
        return copy_workflow(tmp_path / name, config)

    return make


# ------------------------------------------------------------------ a synthetic cohort table (stage 4)

INDICATIONS = ["CTA"] * 14 + ["OA"] * 8 + ["PTD"] * 4 + ["RA"] * 3 + ["OCD"] * 2 + ["PA"]
SURGEONS = ["S1"] * 10 + ["S2"] * 9 + ["S3"] * 6 + ["S4"] * 5 + ["S5", "S6"]


def make_synthetic_cohort(seed: int = 7, n: int = 32) -> pd.DataFrame:
    """32 shoulders like thesis 5.2: 6 indications (one with a single shoulder), 6 surgeons of whom
    two operated once, a few eccentric glenospheres; prolongation depends on sex and surgeon. The
    columns are the geometry stage's cohort table's (rtsa.geometry.targets.COHORT)."""
    rng = np.random.default_rng(seed)
    sex = np.array(["F"] * 22 + ["M"] * 10)[rng.permutation(n)]
    side = rng.choice(["L", "R"], n)
    surgeon = np.array(SURGEONS)[rng.permutation(n)]
    indication = np.array(INDICATIONS)[rng.permutation(n)]
    glenosphere = np.array(["concentric"] * 26 + ["eccentric"] * 6)[rng.permutation(n)]
    height = np.where(sex == "F", rng.normal(161, 6, n), rng.normal(175, 7, n))
    weight = np.where(sex == "F", rng.normal(74, 12, n), rng.normal(86, 12, n))
    surgeon_effect = pd.Series({"S1": 3.0, "S2": 0.0, "S3": -4.0, "S4": 1.0, "S5": 0.0, "S6": 0.0})
    axial = 15.2 + np.where(sex == "F", 1.5, -3.0) + surgeon_effect[surgeon].to_numpy() + rng.normal(0, 4.5, n)
    lateral = rng.normal(11.8, 4.5, n)
    cor_m, cor_i = rng.normal(19.9, 7.9, n), rng.normal(6.2, 7.4, n)
    ch_m, ch_i = rng.normal(4.2, 7.5, n), rng.normal(17.2, 9.8, n)
    cohort = pd.DataFrame({
        "shoulder_id": [f"P{i:02d}_{s}" for i, s in enumerate(side)], "patient_id": [f"P{i:02d}" for i in range(n)],
        "side": side, "sex": sex, "age_years": rng.normal(70, 8, n).round(0), "height_cm": height,
        "weight_kg": weight, "bmi_kg_m2": weight / (height / 100) ** 2, "indication": indication,
        "surgeon": surgeon, "glenosphere": glenosphere, "cor_medial_mm": cor_m, "cor_inferior_mm": cor_i,
        "prolongation_axial_mm": axial, "prolongation_lateral_mm": lateral,
        "prolongation_total_mm": np.hypot(axial, lateral), "change_medial_mm": ch_m, "change_inferior_mm": ch_i,
        "change_total_mm": np.hypot(ch_m, ch_i),
    })
    # the fits' quality, as the geometry stage's cohort table has it (drawn last: the columns above
    # stay as they were)
    mag = rng.normal(12.0, 3.0, n)
    return cohort.assign(magnification_preop_pct=mag, magnification_postop_pct=mag + rng.normal(0.5, 1.0, n),
                         clavicle_ratio=rng.normal(1.0, 0.02, n), iou_preop=rng.uniform(0.93, 0.99, n),
                         iou_postop=rng.uniform(0.93, 0.99, n), iou_clavicle=rng.uniform(0.93, 0.99, n),
                         cut_below_centre_mm=rng.uniform(3.0, 12.0, n), cut_angle_deg=rng.normal(135.0, 3.0, n))


# ----------------------------------------------------------------- synthetic shoulders (stages 2-3)
# A synthetic shoulder: a humerus surface (head sphere, tuberosity ellipsoid, shaft capsule;
# marching cubes of their signed distance), its preoperative AP contour (convex hull of the
# projected nodes after an arm rotation, at a known magnification, rotation and shift), a clavicle
# outline, and a postoperative radiograph with the head resected, the humerus displaced by a known
# d_H from a known COR, and the implant's edge points (humeral-component body and glenosphere anchor).

SPACING = 0.136


def _sdf(p):
    head = np.linalg.norm(p, axis=-1) - 22.0
    a, b = np.array([6.0, 0, -10]), np.array([6.0, 0, -150])
    ab = b - a
    t = np.clip(((p - a) @ ab) / (ab @ ab), 0, 1)
    shaft = np.linalg.norm(p - (a + t[..., None] * ab), axis=-1) - 11.0
    tub = (np.linalg.norm((p - np.array([18.0, 6.0, -8.0])) / np.array([9.0, 8.0, 14.0]), axis=-1) - 1) * 8.0
    return np.maximum(np.minimum(np.minimum(head, shaft), tub), -140.0 - p[..., 2])


def synthetic_mesh(step: float = 2.5) -> trimesh.Trimesh:
    import trimesh
    from skimage.measure import marching_cubes

    xs, ys, zs = np.arange(-30, 34, step), np.arange(-28, 30, step), np.arange(-144, 28, step)
    g = np.stack(np.meshgrid(xs, ys, zs, indexing="ij"), -1)
    v, f, _, _ = marching_cubes(_sdf(g), 0.0, spacing=(step,) * 3)
    return trimesh.Trimesh(v + [xs[0], ys[0], zs[0]], f, process=True)


def _rotz(deg):
    a = np.radians(deg)
    return np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])


def _sim(p, mag, gamma, t):
    g = np.radians(gamma)
    r = np.array([[np.cos(g), -np.sin(g)], [np.sin(g), np.cos(g)]])
    return (1 + mag / 100) * np.asarray(p) @ r.T + t


def _hull(p):
    import shapely

    return np.asarray(shapely.MultiPoint(p).convex_hull.exterior.coords)[:-1]


def _clavicle():
    s = np.linspace(0, 1, 40)
    ell = -14.0 - 85 * s  # side L: medial is -x
    sup = 34 + 6 * np.sin(np.pi * s) - 3 * s
    w = 11 + 4 * np.sin(np.pi * s * 0.8 + 0.4)
    return np.vstack([np.column_stack([ell, sup + w / 2]), np.column_stack([ell, sup - w / 2])[::-1]])


def synthetic_case(mesh, *, rot_pre=0.0, rot_post=30.0, mpre=12.0, mpost=12.5, gamma=2.0, cor=(-4.0, -3.0),
                   prolong=20.0, resect_mm=2.0):
    """(preop, postop, truth) for a left shoulder (lateral = +x, medial = -x), image mm."""
    from rtsa.geometry.shoulder import RadiographInput

    v = np.asarray(mesh.vertices)
    clav = _clavicle()
    t_pre, t_post = np.array([120.0, -80.0]), np.array([110.0, -85.0])
    pre = RadiographInput(_sim(_hull((v @ _rotz(rot_pre).T)[:, [0, 2]]), mpre, 0, t_pre), _sim(clav, mpre, 0, t_pre))
    cor = np.asarray(cor, float)
    head_centre_post = cor + np.array([0.0, -prolong])  # where the head centre is after surgery
    # resection: the articular surface (nodes on the head sphere) is gone
    kept = v[np.linalg.norm(v, axis=1) > 22.0 + resect_mm]
    post_true = _hull((kept @ _rotz(rot_post).T)[:, [0, 2]] + head_centre_post)
    ts = np.linspace(8, 34, 5)[:, None]
    down, lat = np.array([0.0, -1.0]), np.array([1.0, 0.0])
    dm = np.array([-1.0, 0.05]) / np.hypot(1.0, 0.05)
    nm = np.array([-dm[1], dm[0]])
    t2 = np.linspace(8, 22, 5)[:, None]

    def s(p):
        return _sim(p, mpost, gamma, t_post)

    post = RadiographInput(s(post_true), s(clav), (s(cor + ts * down + 18.3 * lat), s(cor + ts * down - 18.3 * lat)),
                           (s(cor + t2 * dm + 4.5 * nm), s(cor + t2 * dm - 4.5 * nm)))
    truth = {"cor_medial_mm": -cor[0], "cor_inferior_mm": -cor[1], "change_total_mm": float(np.linalg.norm(head_centre_post))}
    return pre, post, truth


def cheap_settings(**kw) -> GeometrySettings:
    """Few views and magnifications: a test-sized run of the unchanged method (every other
    setting as in config/config.yaml)."""
    base = dict(rotation_increment_deg=30.0, magnification_range_pct=(11.0, 13.0), magnification_step_pct=0.5,
                keep_views=2, mesh_nodes=None)
    base.update(kw)
    return geometry_settings(**base)


def sensitivity_case():
    """(inputs, base settings, default result, truth) of the sensitivity tests' synthetic left
    shoulder (humerus prolonged 20 mm): its ShoulderInputs, :func:`cheap_settings` and the default fit."""
    from rtsa.verification.sensitivity import ShoulderInputs, run_default

    mesh = synthetic_mesh()
    pre, post, truth = synthetic_case(mesh, prolong=20.0)
    inputs = ShoulderInputs("S1", "P1", "L", "concentric", pre, post, mesh=mesh)
    base = cheap_settings()
    return inputs, base, run_default(inputs, base), truth


CASE_MARGIN_PX = 100.0


def write_case_files(folder, n_shoulders: int = 3, *, excluded=()):
    """A geometry sheet with STL 'CT's, DICOM radiographs and Fiji-style CSVs (pixels)."""
    from rtsa.io.ct import write_stl
    from rtsa.io.dicom import write_radiograph
    import datetime as dt

    folder.mkdir(parents=True, exist_ok=True)
    mesh = synthetic_mesh()
    rows = []
    for i in range(n_shoulders):
        sid = f"T{i + 1:02d}"
        d = folder / "shoulders" / sid
        d.mkdir(parents=True, exist_ok=True)
        write_stl(mesh, d / "humerus.stl")
        pre, post, _ = synthetic_case(mesh, rot_pre=0.0, rot_post=30.0, prolong=15.0 + 3 * i)
        for name, r in (("preop", pre), ("postop", post)):
            parts = [(0, r.humerus), (1, r.clavicle)]
            if r.component_edges is not None:
                parts += [(2, r.component_edges[0]), (3, r.component_edges[1]), (4, r.anchor_edges[0]),
                          (5, r.anchor_edges[1])]
            pts = np.vstack([p for _, p in parts])
            ctr = np.concatenate([[k] * len(p) for k, p in parts])
            # pixels, shifted into the image (the method is translation invariant); the image holds every point
            x, y = pts[:, 0] / SPACING + CASE_MARGIN_PX, -pts[:, 1] / SPACING
            shape = (int(np.ceil(y.max() + CASE_MARGIN_PX)), int(np.ceil(x.max() + CASE_MARGIN_PX)))
            write_radiograph(d / f"{name}.dcm", np.zeros(shape, np.uint16), patient_id=f"TP{i + 1}", sex="F",
                             age_years=70, study_date=dt.date(2016, 1, 1), **film_spacing(pixel_spacing_mm=SPACING))
            pd.DataFrame({" ": np.arange(1, len(pts) + 1), "X": x, "Y": y,
                          "Counter": ctr}).to_csv(d / f"{name}.csv", index=False)
        base = f"shoulders/{sid}"
        rows.append({"shoulder_id": sid, "patient_id": f"TP{i + 1}", "side": "L", "sex": "F", "age_years": 70,
                     "height_cm": 165, "weight_kg": 70, "indication": "CTA", "surgeon": "S1",
                     "glenosphere": "concentric", "ct": f"{base}/humerus.stl", "preop_radiograph": f"{base}/preop.dcm",
                     "postop_radiograph": f"{base}/postop.dcm", "preop_segmentation": f"{base}/preop.csv",
                     "postop_segmentation": f"{base}/postop.csv",
                     "exclude": "yes" if sid in excluded else "no",
                     "exclusion_reason": "test" if sid in excluded else ""})
    sheet = folder / "shoulders.tsv"
    pd.DataFrame(rows).to_csv(sheet, sep="\t", index=False)
    return sheet


def planned_rules(wd, cfg, targets) -> set[str]:
    """The rules a dry run with ``cfg`` plans for ``targets`` (the job-stats table's rule column)."""
    import itertools

    write_config(wd, cfg)
    out = run_snakemake(wd, "-n", *targets).stdout
    if "Job stats:" not in out:
        return set()
    rows = (line.split() for line in out.split("Job stats:")[1].splitlines()[3:])
    return {words[0] for words in itertools.takewhile(lambda w: w and w[0] != "total", rows)}
