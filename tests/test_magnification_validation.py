"""The automatic edge reading on the whole default demo (98 whole films) against the truth, by
condition: the criteria of docs/magnification.md, "Automatic reading". Minutes: not in the
default run (``pytest -m validation -k magnification``)."""

from __future__ import annotations

import pandas as pd
import pytest

from conftest import load_config, measure_study_kw

pytestmark = pytest.mark.validation


@pytest.fixture(scope="module")
def conditions(tmp_path_factory):
    from rtsa.demo.generate import generate_magnification
    from rtsa.magnification import AutoreadSettings, autoread_study, conditions_table, measure_study

    cfg = load_config()
    mag = cfg["magnification"]
    out = tmp_path_factory.mktemp("demo")
    paths = generate_magnification(cfg["demo"]["magnification"], cfg["demo"]["seed"], out,
                                   edge_click_sd_mm=cfg["demo"]["geometry"]["edge_click_sd_mm"])
    auto = autoread_study(paths["sheet"], out, out / "auto", AutoreadSettings.from_config(mag),
                          observer=mag["auto_observer"], spacing_tag=mag["spacing_tag"],
                          spacing_fallback=mag["spacing_fallback"], device_correction=mag["device_correction"])
    for image in (out / "auto").iterdir():  # the automatic reading as one more observer
        (paths["annotations"] / image.name / "auto.csv").write_bytes((image / "auto.csv").read_bytes())
    _, per_image, _ = measure_study(paths["sheet"], out, paths["annotations"], **measure_study_kw())
    truth = pd.read_csv(paths["ground_truth"], sep="\t", keep_default_na=False)
    table = conditions_table(auto, per_image, truth, mag["auto_observer"])
    print(table.to_string())
    return table.set_index(["condition", "level"]), auto


def test_issue_27s_criteria_on_the_default_demo(conditions):
    table, auto = conditions
    every = table.loc[("all", "all")]
    assert every.read_fraction >= 0.95
    assert every.mae_pct <= 0.15
    assert every.n_unreadable_refused == every.n_unreadable == 4
    assert every.n_refused_without_reason == 0
    assert (auto.loc[auto.status == "refused", "reason"].str.len() > 0).all()


def test_no_condition_is_read_below_nine_in_ten_or_off_by_more_than_a_fifth_of_a_point(conditions):
    table, _ = conditions
    readable = table[table.n_readable > 0]
    assert (readable.read_fraction >= 0.9).all(), readable[readable.read_fraction < 0.9]
    assert (readable.mae_pct <= 0.2).all(), readable[readable.mae_pct > 0.2]
