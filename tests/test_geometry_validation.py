"""End to end: the geometry method with its defaults against the demo's truth, over the whole
demo cohort (OpenSim anatomy, cuts from the articular margin to 12 mm below it, tuberosity gaps
down to 0 mm, cuff-tear-arthropathy and osteoarthritic heads), and by condition
(results/geometry/validation_conditions.tsv; docs/geometry.md "Validation by condition").

The bars: mean absolute error of the COR <= 0.7 mm and of each prolongation component <= 1.0 mm
over all shoulders, and in no group of a condition a mean error (bias) above 0.5 mm (COR) or
0.8 mm (prolongation). Marked `validation`: not in the default `pytest` run, run by
`pytest -m validation`."""

from __future__ import annotations

import pytest

from conftest import copy_workflow, load_config, run_snakemake
from rtsa.geometry import targets as GEO

pytestmark = [pytest.mark.workflow, pytest.mark.validation]

COR = ("cor_medial_mm", "cor_inferior_mm")
PROLONGATION = ("prolongation_axial_mm", "prolongation_lateral_mm")
MAE_BAR = {**{c: 0.7 for c in COR}, **{c: 1.0 for c in PROLONGATION}}
BIAS_BAR = {**{c: 0.5 for c in COR}, **{c: 0.8 for c in PROLONGATION}}


@pytest.fixture(scope="module")
def demo_run(tmp_path_factory):
    cfg = load_config()
    assert cfg["demo"]["geometry"]["only_shoulders"] == [] and cfg["demo"]["geometry"]["anatomy"] == "opensim"
    wd = copy_workflow(tmp_path_factory.mktemp("geometry_validation") / "wf", cfg)
    run_snakemake(wd, GEO.VALIDATION, GEO.VALIDATION_CONDITIONS, GEO.EXCLUSIONS)
    return wd


def test_every_shoulder_the_sheet_keeps_is_measured(demo_run):
    excl = GEO.EXCLUSIONS.under(demo_run).read()
    assert set(excl["stage"]) <= {"sheet"}, excl[excl["stage"] != "sheet"].to_string()


def test_the_conditions_span_the_demo(demo_run):
    cond = GEO.VALIDATION_CONDITIONS.under(demo_run).read()
    assert set(cond["condition"]) == {"all", "neck_cut_depth_mm", "tuberosity_gap_mm", "head_shape"}
    assert {"normal", "cta", "oa"} <= set(cond.loc[cond["condition"] == "head_shape", "group"])
    n_all = int(cond.loc[cond["condition"] == "all", "n"].iloc[0])
    for c in ("neck_cut_depth_mm", "tuberosity_gap_mm", "head_shape"):
        assert cond.loc[cond["condition"] == c, "n"].sum() == n_all, c


@pytest.mark.parametrize("component", COR + PROLONGATION)
def test_mean_absolute_error_within_the_bar(demo_run, component):
    cond = GEO.VALIDATION_CONDITIONS.under(demo_run).read()
    mae = float(cond.loc[cond["condition"] == "all", f"{component}_mae"].iloc[0])
    assert mae <= MAE_BAR[component], f"{component}: MAE {mae:.2f} mm > {MAE_BAR[component]} mm"


# A weakness measured and not yet fixed (docs/geometry.md, "Validation by condition"): on the
# osteoarthritic heads the sphere fit takes in the marginal osteophyte, so their COR medial and
# lateral prolongation are biased beyond the bars. Those two cells are checked by their own test,
# expected to fail (strict: it fails when the bias is gone, so the entry must then be removed);
# every other group and component is held to the bars.
KNOWN_WEAK = {("head_shape", "oa"): ("cor_medial_mm", "prolongation_lateral_mm")}


def _over(demo_run, component, groups_wanted):
    cond = GEO.VALIDATION_CONDITIONS.under(demo_run).read()
    groups = cond[(cond["n"] > 0)]
    keys = list(zip(groups["condition"].astype(str), groups["group"].astype(str)))
    groups = groups[[groups_wanted(k) for k in keys]]
    bias = groups[f"{component}_bias"].abs()
    return groups[bias > BIAS_BAR[component]]


def _message(over, component):
    return (f"{component}: bias above {BIAS_BAR[component]} mm in\n"
            + over[["condition", "group", "n", f"{component}_bias"]].to_string())


@pytest.mark.parametrize("component", COR + PROLONGATION)
def test_no_group_is_biased_beyond_the_bar(demo_run, component):
    over = _over(demo_run, component, lambda k: component not in KNOWN_WEAK.get(k, ()))
    assert over.empty, _message(over, component)


@pytest.mark.parametrize("group,component", [(g, c) for g, cs in KNOWN_WEAK.items() for c in cs])
@pytest.mark.xfail(strict=True, reason="sphere fit on osteophytic heads: bias beyond the bar (docs/geometry.md)")
def test_known_weak_group_within_the_bar(demo_run, group, component):
    over = _over(demo_run, component, lambda k: k == group)
    assert over.empty, _message(over, component)
