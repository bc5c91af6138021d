"""One contract per results table: where it is, what a row is, its columns and their dtypes.

A :class:`Table` *is* the table's path (a ``str`` subclass: rules, f-strings, ``open()`` and
Snakemake take it unchanged), relative to the working directory, and carries the rest of the
contract: a one-line description of what a row is, the columns in order with their dtypes.
``TABLE.write(df)`` refuses a frame whose columns differ from the contract (a
:class:`ContractError` naming the table, the missing and the unexpected columns) and writes it
with :func:`rtsa.io.tables.write_tsv` (atomic, the same float format); ``TABLE.read()`` reads it
with the declared dtypes (identifiers stay text), a file that is missing, unreadable or not of
the contract's columns an :class:`rtsa.errors.InputDataError` naming it. Both take another path
for the same table (``TABLE.read(snakemake.input.x)``, a test's copy under a temporary folder:
``TABLE.under(folder)``).

A patterned path (``results/msk/load/{state}/{model}/{trial}_{mode}.tsv``) is one contract for
every file of the pattern: ``TABLE.format(**wildcards)`` fills it in and keeps the contract.

Columns whose number depends on the data or the config are declared with a placeholder,
``"a:{muscle}"``: zero or more consecutive columns of that form (one per muscle of the model),
in that place; ``{name:word|word}`` stands for one of the words (``"{component}_{interval:lo|hi}"``). A column in ``optional`` may be absent; ``ordered=False`` (a checked copy of a
study's sheet, in the sheet's order) checks the names and not their order.

The dtypes (:data:`DTYPES`): ``str``, ``int64``, ``float64``, ``bool``, and two for columns
whose reading depends on the values, as pandas infers them: ``number`` (``int64`` when every
value is whole, else ``float64``: angles on a grid, the settings of a sensitivity grid, counts
that are blank in a summary row) and ``bool|blank`` (``bool``, or ``object`` with blanks where a
row has no value: the two sides of an outer join).
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING

from rtsa.errors import InputDataError

if TYPE_CHECKING:  # pandas is imported where a table is read: the rule files declare contracts without it
    import pandas as pd

STR = "str"  # text; blank = NaN (identifiers such as "007" stay text)
INT = "int64"  # whole numbers, never blank
FLOAT = "float64"  # numbers; blank = NaN
BOOL = "bool"  # True / False, never blank
NUMBER = "number"  # numbers as pandas reads them: int64 when every value is whole, else float64
BOOL_OR_BLANK = "bool|blank"  # True / False, blank where a row has none: bool, else object
DTYPES = (STR, INT, FLOAT, BOOL, NUMBER, BOOL_OR_BLANK)
_READ_AS = {STR: "str", INT: "int64", FLOAT: "float64", BOOL: "bool"}  # passed to read_csv
_PLACEHOLDER = re.compile(r"\{([A-Za-z_][A-Za-z0-9_]*)\}")  # a wildcard of a path
# a placeholder of a column name: {muscle} (any text) or {interval:lo|hi} (one of the words given)
_COLUMN_PLACEHOLDER = re.compile(r"\{[A-Za-z_][A-Za-z0-9_]*(?::([^{}]*))?\}")


class ContractError(ValueError):
    """A frame whose columns are not its table's contract; the message names the table, the
    missing and the unexpected columns."""


def _pattern(name: str) -> re.Pattern | None:
    """The regular expression of a placeholder column (None for a plain name)."""
    out, end = [], 0
    for m in _COLUMN_PLACEHOLDER.finditer(name):
        words = m.group(1)
        out += [re.escape(name[end:m.start()]),
                "(?:" + "|".join(map(re.escape, words.split("|"))) + ")" if words else ".+"]
        end = m.end()
    return re.compile("".join(out) + re.escape(name[end:])) if out else None


class Table(str):
    """A results table's contract; the object is its path (see the module doc).

    ``Table(path, description, columns, optional=(), ordered=True)``: ``columns`` maps each
    column (or placeholder column, ``"F:{muscle}"``) to its dtype, in the table's order."""

    def __new__(cls, path, description: str, columns: Mapping[str, str] | Iterable[tuple[str, str]], *,
                optional: Iterable[str] = (), ordered: bool = True):
        self = super().__new__(cls, str(path))
        self.description = str(description)
        self._columns = tuple((str(c), str(d)) for c, d in (columns.items() if isinstance(columns, Mapping)
                                                            else columns))
        self.optional = frozenset(optional)
        self.ordered = bool(ordered)
        names = [c for c, _ in self._columns]
        bad = {c: d for c, d in self._columns if d not in DTYPES}
        if not names or len(set(names)) != len(names) or bad or not self.optional <= set(names):
            raise ValueError(f"table {path}: a contract needs distinct columns of the dtypes {DTYPES} "
                             f"(and optional columns among them); got {names}, dtypes {bad or 'fine'}, "
                             f"optional {sorted(self.optional)}")
        self._patterns = {c: _pattern(c) for c in names}
        return self

    # -------------------------------------------------------------------------- what it is
    @property
    def columns(self) -> list[str]:
        """The declared columns in order (placeholder columns as declared)."""
        return [c for c, _ in self._columns]

    @property
    def dtypes(self) -> dict[str, str]:
        """Declared column -> dtype."""
        return dict(self._columns)

    @property
    def wildcards(self) -> list[str]:
        """The path's wildcards (``{state}``), empty for a single file."""
        return list(dict.fromkeys(_PLACEHOLDER.findall(str(self))))

    def __reduce__(self):
        return (_table, (str(self), self.description, self._columns, tuple(sorted(self.optional)), self.ordered))

    def format(self, *args, **wildcards) -> Table:
        """The same contract with the path's wildcards filled in (a ``{name}`` given as itself
        stays a wildcard)."""
        return self.at(str.format(self, *args, **wildcards))

    def at(self, path, description: str | None = None) -> Table:
        """The same columns at another path (another folder, another stage's files of the same form)."""
        return Table(path, self.description if description is None else description, self._columns,
                     optional=self.optional, ordered=self.ordered)

    def under(self, root) -> Table:
        """The same table below another working directory (``root / path``)."""
        return self.at(Path(root) / str(self))

    def describe(self) -> str:
        """The contract in words: path, what a row is, the columns and their dtypes."""
        cols = ", ".join(f"{c} ({d}{', optional' if c in self.optional else ''})" for c, d in self._columns)
        return f"{self}: one row per {self.description}; columns {cols}"

    # ------------------------------------------------------------------------ the check
    def declared(self, name: str) -> str | None:
        """The declared column ``name`` is (itself, or the placeholder column it is one of; None)."""
        if name in self._patterns:
            return name
        for column, rx in self._patterns.items():
            if rx is not None and rx.fullmatch(name) and name not in self._patterns:
                return column
        return None

    def problems(self, columns) -> list[str]:
        """What is wrong with a table of ``columns`` (empty: they are the contract's)."""
        columns = [str(c) for c in columns]
        out = []
        missing = [c for c, _ in self._columns
                   if self._patterns[c] is None and c not in self.optional and c not in columns]
        unexpected = [c for c in columns if self.declared(c) is None]
        repeated = sorted({c for c in columns if columns.count(c) > 1})
        if missing:
            out.append(f"missing {missing}")
        if unexpected:
            out.append(f"unexpected {unexpected}")
        if repeated:
            out.append(f"repeated {repeated}")
        if not out and self.ordered:
            rank = {c: i for i, c in enumerate(self.columns)}
            order = [rank[self.declared(c)] for c in columns]
            if order != sorted(order):
                out.append(f"in another order than {self.columns}: {columns}")
        return out

    def check(self, df: pd.DataFrame, path=None) -> pd.DataFrame:
        """``df`` if its columns are the contract's, else a :class:`ContractError` naming the
        table (``path``: the file it was to be written to, default the table's own)."""
        problems = self.problems(df.columns)
        if problems:
            where = self if path is None or str(path) == str(self) else f"{path} (contract {self})"
            raise ContractError(f"table {where}, one row per {self.description}: the frame's columns differ "
                                f"from its contract: {'; '.join(problems)}")
        return df

    def dtypes_of(self, columns) -> dict[str, str]:
        """Column -> declared dtype for a table of ``columns`` (placeholder columns resolved)."""
        return {str(c): self.dtypes[m] for c in columns if (m := self.declared(str(c))) is not None}

    # --------------------------------------------------------------------- write and read
    def write(self, df: pd.DataFrame, path=None, float_format: str = "%.6g") -> Path:
        """Check ``df`` against the contract and write it atomically to ``path`` (default: the
        table's own), as :func:`rtsa.io.tables.write_tsv` writes (same float format)."""
        from rtsa.io.tables import write_tsv

        target = self if path is None else path
        self._complete(target)
        return write_tsv(self.check(df, target), target, float_format=float_format)

    def read(self, path=None, **kwargs) -> pd.DataFrame:
        """The table at ``path`` (default: its own) read with the declared dtypes; further
        keyword arguments go to :func:`rtsa.io.tables.read_tsv` (e.g. the document's NA
        handling). A missing or unreadable file, or one not of the contract's columns, is an
        InputDataError naming it."""
        import pandas as pd

        from rtsa.io.tables import read_tsv

        source = self if path is None else path
        self._complete(source)
        header = read_tsv(source, nrows=0).columns
        problems = self.problems(header)
        if problems:
            raise InputDataError(source, f"not a table of the contract {self} (one row per {self.description}): "
                                         f"{'; '.join(problems)}")
        dtypes = self.dtypes_of(header)
        try:
            df = read_tsv(source, dtype={c: _READ_AS[d] for c, d in dtypes.items() if d in _READ_AS}, **kwargs)
        except (ValueError, TypeError) as exc:
            if isinstance(exc, InputDataError):
                raise
            raise InputDataError(source, f"a column is not of its declared dtype ({self.describe_dtypes(header)}): "
                                         f"{exc}") from exc
        for c, d in dtypes.items():
            kind = df[c].dtype
            fine = (pd.api.types.is_numeric_dtype(kind) and not pd.api.types.is_bool_dtype(kind) if d == NUMBER
                    else _bool_or_blank(df[c]) if d == BOOL_OR_BLANK else True)
            if not fine:
                raise InputDataError(source, f"column {c} is not {d} (read as {kind})")
        return df

    def describe_dtypes(self, columns) -> str:
        return ", ".join(f"{c}: {d}" for c, d in self.dtypes_of(columns).items())

    def _complete(self, path) -> None:
        left = _PLACEHOLDER.findall(str(path))
        if left:
            raise ValueError(f"table {path}: fill in the wildcards {left} first (.format)")


def _table(path, description, columns, optional, ordered) -> Table:
    return Table(path, description, columns, optional=optional, ordered=ordered)


def _bool_or_blank(s: pd.Series) -> bool:
    import pandas as pd

    if pd.api.types.is_bool_dtype(s.dtype):
        return True
    values = s.dropna()
    return s.dtype == object and all(isinstance(v, bool) for v in values) or values.empty


def tables_of(module) -> dict[str, Table]:
    """The contracts a module declares: attribute name -> Table (a stage's targets module)."""
    return {k: v for k, v in vars(module).items() if isinstance(v, Table) and not k.startswith("_")}
