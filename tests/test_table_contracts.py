"""One contract per results table (rtsa.io.Table, declared in each stage's targets module):
the contract is the path (a str), reads with its dtypes, refuses to write a frame of other
columns, keeps itself through .format() and pickling; every table a rule writes under results/
has one and every contract is a rule's output; the document names tables only by their contracts."""

from __future__ import annotations

import pickle
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from conftest import ROOT, copy_workflow
from rtsa.errors import InputDataError
from rtsa.io import BOOL, BOOL_OR_BLANK, FLOAT, INT, NUMBER, STR, ContractError, Table, write_tsv
from rtsa.report.tables import STAGES, UnknownTableError, contracts, resolve, unique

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


# ------------------------------------------------------------------- every stage's declarations
def _example(table: Table, rows: int = 3) -> pd.DataFrame:
    """A small frame of a contract's columns (a placeholder column twice), values of each dtype."""
    rng = np.random.default_rng(len(table.columns))
    data = {}
    for c, d in table.dtypes.items():
        names = [re.sub(r"\{(\w+)(:([^|}]*)[^}]*)?\}", lambda m: m.group(3) or f"{m.group(1)}{k}", c) for k in (1, 2)]
        for name in (names if names[0] != c else [c]):
            data[name] = {STR: [f"0{i}" for i in range(rows)], INT: list(range(rows)),
                          FLOAT: list(rng.normal(size=rows)), BOOL: [True, False, True][:rows],
                          NUMBER: [float(i) for i in range(rows)], BOOL_OR_BLANK: [True, None, False][:rows]}[d]
    df = pd.DataFrame(data)
    return df[[c for c in df.columns]]


@pytest.mark.parametrize("name", sorted(contracts()), ids=str)
def test_every_declared_table_round_trips_with_its_dtypes(name, tmp_path):
    table = contracts()[name]
    assert table.description and "{" not in table.description
    filled = table.format(**{w: "x1" for w in table.wildcards})
    df = _example(table)
    path = filled.under(tmp_path).write(df)
    back = table.read(path)
    assert list(back.columns) == list(df.columns)
    expected = {STR: "str", INT: "int64", FLOAT: "float64", BOOL: "bool", NUMBER: "int64", BOOL_OR_BLANK: "object"}
    for c, d in table.dtypes_of(back.columns).items():
        assert str(back[c].dtype) == expected[d], (name, c, d, back[c].dtype)
    assert back.iloc[:, 0].notna().all()
    # the bytes are write_tsv's, so a table written through its contract is the table written before
    write_tsv(df, tmp_path / "plain.tsv")
    assert Path(path).read_bytes() == (tmp_path / "plain.tsv").read_bytes()


def test_the_registry_names_every_stage_and_an_unknown_name_is_an_error():
    names = contracts()
    assert {n.split(".")[0] for n in names} == set(STAGES)
    assert len(unique()) == 68  # the workflow's results tables (with check, variants, validation by condition, patients)
    assert names["cohort.INPUT"] is names["geometry.COHORT"]  # a stage's input, the other's output
    assert resolve("surgery.COMPARISON(state=rtsa)") == "results/surgery/comparison_rtsa.tsv"
    with pytest.raises(UnknownTableError, match="'surgery.NOTHING'"):
        resolve("surgery.NOTHING")
    with pytest.raises(UnknownTableError, match="takes the wildcards"):
        resolve("surgery.COMPARISON(trial=abd01)")


def test_the_findings_tables_of_both_chapters_share_their_columns():
    from rtsa.msk import FINDING_COLUMNS
    from rtsa.msk import targets as msk
    from rtsa.surgery import targets as surgery

    assert msk.PUBLISHED.columns == surgery.PUBLISHED.columns == FINDING_COLUMNS
    assert msk.LOAD.columns == surgery.LOAD.columns


# --------------------------------------------------------------------- the rules and the contracts
def _rule_outputs(workdir: Path) -> dict[str, list[str]]:
    """Rule -> its output files as written in the rule (wildcards without their constraints)."""
    from snakemake.api import SnakemakeApi
    from snakemake.settings.types import OutputSettings, ResourceSettings

    with SnakemakeApi(OutputSettings(enable_file_logging=False)) as api:
        wf = api.workflow(ResourceSettings(cores=1), snakefile=workdir / "Snakefile", workdir=workdir)
        return {r.name: [re.sub(r"\{(\w+),[^}]*\}", r"{\1}", str(o)) for o in r.output] for r in wf._workflow.rules}


def _regex(pattern: str) -> re.Pattern:
    return re.compile(re.sub(r"\\\{(\w+)\\\}", r"[^/]+", re.escape(pattern)))


def contract_of(path: str, tables) -> Table | None:
    """The contract of a file (or a pattern of files) a rule writes: the table of that path, else
    the most specific patterned table it is a file of."""
    sample = re.sub(r"\{\w+\}", "w", path)
    exact = [t for t in tables if str(t) == path]
    if exact:
        return exact[0]
    hits = [t for t in tables if t.wildcards and _regex(t).fullmatch(sample)]
    return max(hits, key=lambda t: len(re.sub(r"\{\w+\}", "", str(t))), default=None)


# written under results/ without a contract: the demo's raw data (its sheets and ground truth are
# inputs in the study's formats, docs/data-formats.md), per-shoulder JSON/STL, geometry parquet,
# figures and the document itself (none is a .tsv results table)
NOT_TABLES = ("results/demo/",)


@pytest.fixture(scope="module")
def rule_outputs(tmp_path_factory):
    return _rule_outputs(copy_workflow(tmp_path_factory.mktemp("contracts") / "wf"))


def test_every_table_a_rule_writes_has_a_contract(rule_outputs):
    tables = list(unique().values())
    written = {(rule, f) for rule, files in rule_outputs.items() for f in files
               if f.startswith("results/") and f.endswith(".tsv") and not f.startswith(NOT_TABLES)}
    assert len(written) > 50
    assert sorted(f"{rule}: {f}" for rule, f in written if contract_of(f, tables) is None) == []
    # one writer per file
    by_file = {}
    for rule, f in written:
        by_file.setdefault(f, set()).add(rule)
    assert {f: r for f, r in by_file.items() if len(r) > 1} == {}


def test_every_contract_is_the_output_of_a_rule(rule_outputs):
    files = [f for fs in rule_outputs.values() for f in fs]
    tables = list(unique().values())
    made = {str(contract_of(f, tables)) for f in files if f.endswith(".tsv")}
    assert sorted(str(t) for t in tables if str(t) not in made) == []


def test_the_document_names_tables_only_by_their_contracts():
    text = (ROOT / "workflow" / "report" / "dissertation.yaml").read_text()
    assert "results/" not in text
    spec = yaml.safe_load(text)
    names = []
    for ch in spec["chapters"]:
        names += ch.get("requires", []) + [t["file"] for t in ch.get("tables", [])]
        names += [s["file"] for s in ch.get("sentences", [])] + [g["index"] for g in ch.get("galleries", [])]
        names += [f[k] for f in ch.get("flows", []) for k in ("cohort", "exclusions")]
        for key in ("method", "missing"):
            names += re.findall(r"""(?:value|n_rows|path)\(\s*["']([^"']+)["']""", ch.get(key, ""))
        for t in ch.get("tables", []):
            names += re.findall(r"""path\(\s*["']([^"']+)["']""", t["title"])
    assert len(names) > 60
    for name in names:
        assert isinstance(resolve(name), Table), name
