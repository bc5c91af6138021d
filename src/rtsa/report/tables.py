"""Every stage's results tables by name: the registry through which the document
(workflow/report/dissertation.yaml) and the tests name a table.

A table's name is ``<stage>.<NAME>``: the :class:`rtsa.io.Table` ``NAME`` of
``rtsa.<stage>.targets`` (``magnification.ICC`` is ``rtsa.magnification.targets.ICC``). A
patterned table takes its wildcards in parentheses, ``verification.SENS_TABLE(analysis=rotation)``,
and is then the file of those values, its contract kept. An unknown name is an error naming it.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Mapping
from importlib import import_module

from rtsa.io import Table, tables_of

# the stages whose targets modules declare results tables, in data-flow order
STAGES = ("magnification", "geometry", "verification", "cohort", "msk", "surgery", "uncertainty", "patients",
          "report")
_NAME = re.compile(r"^\s*([a-z_]+)\.([A-Z][A-Z0-9_]*)\s*(?:\((.*)\))?\s*$")


class UnknownTableError(ValueError):
    """A table name that names no contract (or gives the wrong wildcards); the message names it."""


@functools.cache
def contracts() -> dict[str, Table]:
    """``<stage>.<NAME>`` -> contract, every stage's (a table a stage re-exports under a second
    name, such as the cohort stage's input, is listed under both)."""
    out = {}
    for stage in STAGES:
        for name, table in tables_of(import_module(f"rtsa.{stage}.targets")).items():
            out[f"{stage}.{name}"] = table
    return out


def unique(registry: Mapping[str, Table] | None = None) -> dict[str, Table]:
    """Path -> contract, each table once (under the first name it is registered with)."""
    out: dict[str, Table] = {}
    for table in (contracts() if registry is None else registry).values():
        out.setdefault(str(table), table)
    return out


def resolve(name: str, registry: Mapping[str, Table] | None = None) -> Table:
    """The table a name names (``magnification.ICC``, ``verification.SENS_TABLE(analysis=rotation)``),
    a patterned one with its wildcards filled in."""
    registry = contracts() if registry is None else registry
    m = _NAME.match(str(name))
    table = registry.get(f"{m.group(1)}.{m.group(2)}") if m else None
    if table is None:
        raise UnknownTableError(f"unknown table {name!r}: a table is named <stage>.<NAME> after its contract in "
                                f"rtsa.<stage>.targets, e.g. {next(iter(registry), 'magnification.ICC')!r}")
    wildcards = {}
    for part in filter(None, (p.strip() for p in (m.group(3) or "").split(","))):
        key, sep, value = part.partition("=")
        if not sep or not key.strip():
            raise UnknownTableError(f"table {name!r}: wildcards are given as (name=value, ...)")
        wildcards[key.strip()] = value.strip()
    if set(wildcards) != set(table.wildcards):
        raise UnknownTableError(f"table {name!r}: {m.group(1)}.{m.group(2)} ({table}) takes the wildcards "
                                f"{table.wildcards}, got {sorted(wildcards)}")
    return table.format(**wildcards) if wildcards else table
