"""One contract per results table (rtsa.io.Table): the contract is the path (a str), reads with
its dtypes, refuses to write a frame of other columns, keeps itself through .format() and pickling."""

from __future__ import annotations

import pickle
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from rtsa.errors import InputDataError
from rtsa.io import BOOL, FLOAT, INT, NUMBER, STR, ContractError, Table, write_tsv

SHOULDERS = Table("results/x/{shoulder}.tsv", "shoulder of a made-up stage", {
    "shoulder_id": STR, "n": INT, "value": FLOAT, "angle": NUMBER, "ok": BOOL, "a:{muscle}": FLOAT, "note": STR},
    optional=("note",))


# ---------------------------------------------------------------------------------- the type
def test_a_contract_is_its_path():
    t = SHOULDERS.format(shoulder="S1")
    assert isinstance(t, Table) and isinstance(t, str) and t == "results/x/S1.tsv"
    assert f"{t}" == "results/x/S1.tsv" and repr(t) == repr("results/x/S1.tsv") and Path(t).name == "S1.tsv"
    assert t.columns == SHOULDERS.columns and t.dtypes == SHOULDERS.dtypes and t.description == SHOULDERS.description
    assert SHOULDERS.wildcards == ["shoulder"] and t.wildcards == []
    assert SHOULDERS.format(shoulder="{shoulder}") == SHOULDERS  # a wildcard given as itself stays one
    assert {t: 1}["results/x/S1.tsv"] == 1  # hashes as its path (Snakemake's sets of outputs)


def test_a_contract_survives_pickling_with_its_columns():
    t = pickle.loads(pickle.dumps(SHOULDERS.format(shoulder="S1"), protocol=4))
    assert type(t) is Table and t == "results/x/S1.tsv"
    assert t.dtypes == SHOULDERS.dtypes and t.optional == SHOULDERS.optional and t.ordered


def _frame(**extra):
    return pd.DataFrame({"shoulder_id": ["007", "S2"], "n": [1, 2], "value": [1.5, np.nan], "angle": [30, 60],
                         "ok": [True, False], "a:Deltoid": [0.0, 0.25], "a:Biceps": [0.0, 0.0], **extra})


def test_write_refuses_a_frame_of_other_columns_naming_the_table(tmp_path):
    t = SHOULDERS.format(shoulder="S1").under(tmp_path)
    t.write(_frame())
    t.write(_frame(note=["x", ""]))  # an optional column
    bad = _frame(extra=[1, 2]).drop(columns=["n"])
    with pytest.raises(ContractError) as err:
        t.write(bad)
    msg = str(err.value)
    assert str(t) in msg and "shoulder of a made-up stage" in msg
    assert "missing ['n']" in msg and "unexpected ['extra']" in msg
    with pytest.raises(ContractError, match="in another order"):
        t.write(_frame()[["n", "shoulder_id", "value", "angle", "ok", "a:Deltoid", "a:Biceps"]])
    with pytest.raises(ContractError, match="in another order"):  # a placeholder's columns stay together
        t.write(_frame()[["shoulder_id", "n", "value", "a:Deltoid", "angle", "ok", "a:Biceps"]])
    with pytest.raises(ValueError, match="wildcards"):
        SHOULDERS.write(_frame())  # a pattern is filled in first


def test_write_is_write_tsv(tmp_path):
    """The same bytes as the project's writer (its float format), written atomically."""
    df = _frame(note=["a", None]).assign(value=[1 / 3, 2e-9])
    SHOULDERS.format(shoulder="S1").under(tmp_path).write(df)
    write_tsv(df, tmp_path / "plain.tsv")
    assert (tmp_path / "results/x/S1.tsv").read_bytes() == (tmp_path / "plain.tsv").read_bytes()
    assert not [p for p in (tmp_path / "results/x").iterdir() if p.name.startswith(".")]  # no temporary left


def test_read_applies_the_dtypes_and_names_the_file(tmp_path):
    t = SHOULDERS.format(shoulder="S1").under(tmp_path)
    t.write(_frame())
    df = t.read()
    assert df["shoulder_id"].tolist() == ["007", "S2"]  # identifiers stay text
    assert df["n"].dtype == "int64" and df["value"].dtype == "float64" and df["ok"].dtype == bool
    assert df["angle"].dtype == "int64"  # number: whole values read as int, as written
    assert df["a:Biceps"].dtype == "float64"  # a placeholder column has the placeholder's dtype
    with pytest.raises(InputDataError, match=re.escape(str(tmp_path / "results/x/S2.tsv"))):
        SHOULDERS.format(shoulder="S2").under(tmp_path).read()  # missing: read_tsv's error, naming the file
    pd.DataFrame({"shoulder_id": ["S1"]}).to_csv(tmp_path / "other.tsv", sep="\t", index=False)
    with pytest.raises(InputDataError, match=r"other\.tsv: not a table of the contract .*missing \['n'"):
        SHOULDERS.read(tmp_path / "other.tsv")
    _frame().assign(n=["1", "two"]).to_csv(tmp_path / "text.tsv", sep="\t", index=False)
    with pytest.raises(InputDataError, match=r"text\.tsv: a column is not of its declared dtype"):
        SHOULDERS.read(tmp_path / "text.tsv")
    _frame().assign(angle=["30", "x"]).to_csv(tmp_path / "angle.tsv", sep="\t", index=False)
    with pytest.raises(InputDataError, match=r"angle\.tsv: column angle is not number"):
        SHOULDERS.read(tmp_path / "angle.tsv")


def test_an_unordered_contract_and_a_choice_of_words():
    sheet = Table("s.tsv", "row", {"id": STR, "x": FLOAT, "{column}": STR}, ordered=False)
    assert sheet.problems(["x", "extra", "id"]) == []
    assert sheet.problems(["x"]) == ["missing ['id']"]
    intervals = Table("c.tsv", "row", {"id": STR, "{component}_{interval:lo|hi}": FLOAT, "n": INT})
    assert intervals.problems(["id", "a_lo", "a_hi", "b_lo", "b_hi", "n"]) == []
    assert intervals.problems(["id", "a_sd", "n"]) == ["unexpected ['a_sd']"]
    with pytest.raises(ValueError, match="dtypes"):
        Table("t.tsv", "row", {"a": "float"})
