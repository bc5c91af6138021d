"""End to end: stage 3 (virtual surgery + sensitivity) through Snakemake on a small synthetic
geometry sheet (data.geometry.sheet) in a copy of the workflow, with test-sized grids."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import figure_file, run_snakemake, write_case_files

from rtsa.geometry import targets as GEO
from rtsa.io.tables import read_json
from rtsa.verification import targets as VER

GRIDS = {"rotation": [6, 12], "magnification": [89], "ratio": [100], "sphere_area": [20, 25], "nodes": [5000, 2000],
         "resection": [1.5]}
CENTRING = [0.0]  # the schema requires the grid; its on-demand target reads the demo's truth (not run here)
FIGS = ["fig51_sensitivity_rotation", "fig53_sensitivity_ratio"]


@pytest.mark.workflow
def test_stage3_runs_on_a_synthetic_sheet(tmp_path, workflow_copy, repo_config):
    sheet = write_case_files(tmp_path / "data", 3, excluded=("T02",))
    cfg = repo_config
    cfg["data"]["geometry"] = {"sheet": str(sheet), "root": ""}
    cfg["geometry"].update({"rotation_increment_deg": 30.0, "magnification_range_pct": [11.0, 13.0],
                            "keep_views": 2, "mesh_nodes": 5000})
    cfg["verification"].update(n_shoulders=2, seed=1)
    cfg["sensitivity"].update({"n_shoulders": 1, "seed": 2, "grids": {**GRIDS, "centring": CENTRING}})
    cfg["figures"]["dpi"] = 72
    wd = workflow_copy(cfg)
    targets = ([VER.VIRTUAL_SURGERY] + [VER.SENS_LONG.format(analysis=a) for a in GRIDS]
               + [figure_file(f) for f in FIGS])
    run_snakemake(wd, *targets)

    sel = VER.VER_SELECTION.under(wd).read()
    assert sorted(sel.shoulder_id) == ["T01", "T03"]  # T02 is flagged in the sheet
    tab2 = VER.VIRTUAL_SURGERY.under(wd).read()
    assert list(tab2.label) == ["A", "B", "MEAN", "SD"]
    pat = tab2[tab2.row == "patient"]
    assert np.allclose(pat.d_T_mm_raw, np.hypot(pat.inferior_shift_mm_raw, pat.medial_shift_mm_raw))

    drawn = VER.SENS_SELECTION.under(wd).read().shoulder_id.item()
    assert drawn in ("T01", "T03")
    for analysis, grid in GRIDS.items():
        t = VER.SENS_LONG.format(analysis=analysis).under(wd).read()
        n_extra = 1 if analysis in ("magnification", "ratio") else 0
        assert len(t) == len(grid) + n_extra, analysis
        assert list(t.shoulder_id.unique()) == [drawn]
        assert (wd / VER.SENS_TABLE.format(analysis=analysis)).exists()
        assert (wd / VER.SENS_CELLS.format(analysis=analysis, shoulder=drawn)).exists()
    # the analyses of a drawn shoulder in two jobs (rules sensitivity_cells_1 and _2), each analysis in one
    assert sorted(p.name for p in (wd / "benchmarks/sensitivity/cells").glob(f"{drawn}.*.tsv")) == [
        f"{drawn}.1.tsv", f"{drawn}.2.tsv"]
    # the default cell is the geometry stage's own fit of the shoulder (12 views = 30 deg)
    rot = VER.SENS_LONG.format(analysis="rotation").under(wd).read()
    for sid in (drawn,):
        geo = read_json(wd / GEO.SHOULDER_JSON.format(shoulder=sid))
        cell = rot[(rot.shoulder_id == sid) & (rot.value == 12)].iloc[0]
        assert bool(cell.reused) and bool(cell.is_default)
        assert cell.change_total_raw_mm == pytest.approx(geo["results"]["change_total_mm"], rel=1e-5)
    nodes = VER.SENS_LONG.format(analysis="nodes").under(wd).read()
    assert set(nodes.loc[nodes.value == 2000, "n_nodes"]) <= set(range(1900, 2101))
    for f in FIGS:
        assert (wd / figure_file(f)).stat().st_size > 1000
    # the stage's one figure job (figures_verification) drew the figures not asked for too
    for f in ("fig52_sensitivity_magnification", "fig54_sensitivity_sphere_area", "fig55_sensitivity_nodes"):
        assert (wd / figure_file(f)).stat().st_size > 1000
    # with the geometry stage's rules present, `all` plans (stage 3 is built, the other stages remain)
    dry = run_snakemake(wd, "-n", "all").stdout
    assert "sensitivity_cells" not in dry and "figures_verification" not in dry
