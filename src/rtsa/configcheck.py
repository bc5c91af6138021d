"""The configuration checked at workflow start, in one place, with concise messages
(docs/reliability.md). The Snakefile calls :func:`check_config` once, before any rule is read:

* the schemas: every file of config/schema/ validates its part of the config, found by its name
  (:func:`schema_sections`: ``config.schema.yaml`` the whole config, ``<section>.schema.yaml``
  the section, ``demo_<section>`` / ``data_<section>.schema.yaml`` ``demo.<section>`` /
  ``data.<section>``); :func:`validate_node` reports every violation as one line naming the key,
  the value and what is allowed (the schema's description), not the schema dump that
  ``snakemake.utils.validate`` prints;
* the cross-checks (:func:`cross_problems`): what a schema cannot say - the cohort table columns
  the cohort analyses name, the length and order of ranges ([low, high] with low < high), grids
  that reach their stop;
* each stage's own checks: the ``config_problems(config)`` of every stage's targets module that
  has one (:func:`stage_problems`; e.g. trials the msk and surgery sections name).

All raise :class:`ConfigError`; the Snakefile turns it into a WorkflowError before any job runs,
so a wrong setting is never reported later as bad data.
"""

from __future__ import annotations

import importlib
import importlib.util
import pkgutil
from pathlib import Path

import yaml

from rtsa.plausibility import RANGE_KEYS


class ConfigError(ValueError):
    """A setting of config/config.yaml (or a --configfile) that cannot work; the message names it."""


def _dotted(where: str, path) -> str:
    s = where
    for p in path:
        s += f"[{p}]" if isinstance(p, int) else (f".{p}" if s else str(p))
    return s or "(top level)"


def _allowed(error) -> str:
    schema = error.schema if isinstance(error.schema, dict) else {}
    if error.validator == "additionalProperties":
        keys = sorted((schema.get("properties") or {}).keys())
        return f"allowed keys: {', '.join(keys)}" if keys else ""
    if error.validator == "required":  # describe the missing key, not the section
        missing = error.message.split("'")[1] if "'" in error.message else ""
        schema = (schema.get("properties") or {}).get(missing) or {}
    desc = schema.get("description") or "" if isinstance(schema, dict) else ""
    return desc.strip()


def schema_problems(node, schema: dict, where: str = "") -> list[str]:
    """One line per violation: ``config <key>: <problem> (<what is allowed>)``."""
    from jsonschema import Draft202012Validator

    out = []
    for error in sorted(Draft202012Validator(schema).iter_errors(node), key=lambda e: list(map(str, e.absolute_path))):
        allowed = _allowed(error)
        value = "" if error.validator in ("required", "additionalProperties") else f" = {error.instance!r}"
        line = f"config {_dotted(where, error.absolute_path)}{value}: {error.message}"
        if len(line) > 300:
            line = line[:297] + "..."
        out.append(line + (f" ({allowed})" if allowed else ""))
    return out


#: schema file name prefix -> the config section its sections are below
SCHEMA_PARENTS = {"demo_": "demo", "data_": "data"}
SCHEMA_SUFFIX = ".schema.yaml"


def schema_sections(schema_dir: str | Path) -> list[tuple[Path, tuple[str, ...]]]:
    """Every schema file of ``schema_dir`` with the config keys of the node it validates, by the
    file's name (module doc): ``()`` for config.schema.yaml (first), ``("geometry",)`` for
    geometry.schema.yaml, ``("demo", "geometry")`` for demo_geometry.schema.yaml; then by name."""
    out = []
    for path in sorted(Path(schema_dir).glob(f"*{SCHEMA_SUFFIX}")):
        name = path.name.removesuffix(SCHEMA_SUFFIX)
        if name == "config":
            out.insert(0, (path, ()))
            continue
        parent = next((p for prefix, p in SCHEMA_PARENTS.items() if name.startswith(prefix)), None)
        out.append((path, (parent, name.split("_", 1)[1]) if parent else (name,)))
    return out


def validate_node(node, schema_path: str | Path, where: str = "") -> None:
    """Validate ``node`` (the config or one section) against the schema file; ConfigError lists
    every violation concisely."""
    schema = yaml.safe_load(Path(schema_path).read_text())
    problems = schema_problems(node, schema, where)
    if problems:
        raise ConfigError(f"invalid configuration ({Path(schema_path).name}):\n" + "\n".join(problems))


# --------------------------------------------------------------------------- cross-checks
def _range(out: list, key: str, value, *, n: int = 2, allow_empty: bool = False) -> None:
    if allow_empty and (value is None or len(value) == 0):
        return
    if value is None or len(value) != n:
        what = f"{n} numbers" + (" or []" if allow_empty else "")
        out.append(f"config {key} = {value!r}: must be {what} (low to high)")
        return
    if any(b <= a for a, b in zip(value, value[1:])):
        out.append(f"config {key} = {value!r}: must be increasing (low < high)")


def _get(config: dict, dotted: str):
    node = config
    for part in dotted.split("."):
        node = node[part]
    return node


RANGES = [  # (key, count, may be empty)
    ("geometry.magnification_range_pct", 2, True),
    ("geometry.distal_band_mm", 2, False),
    ("geometry.clavicle_ratio_range", 2, False),
    ("msk.curves.l_ce_range", 2, False),
    ("cohort.effect_sizes.cohens_d", 3, False),
    ("cohort.effect_sizes.r", 3, False),
    *((f"plausibility.{k}", 2, False) for k in RANGE_KEYS),
    *((f"demo.geometry.{k}", 2, False) for k in (
        "head_radius_mm", "neck_shaft_angle_deg", "retroversion_deg", "tuberosity_scale", "shaft_radius_mm",
        "shaft_taper", "magnification_range_pct", "postop_ratio_range", "arm_rotation_deg", "abduction_deg",
        "resection_depth", "size_scale", "tuberosity_gap_mm", "glenoid_gap_mm", "neck_cut_depth_mm",
        "clavicle_depth_mm", "collimation_medial_mm", "sid_mm")),
    *((f"demo.geometry.head_changes.{kind}.{k}", 2, False) for kind, keys in (
        ("cta", ("femoralisation_deg", "collapse_depth_mm", "collapse_tilt_deg")),
        ("oa", ("osteophyte_mm", "flattening_mm", "flattening_tilt_deg"))) for k in keys),
    ("magnification.autoread.magnification_range_pct", 2, False),
]
MIN_MAX = [("demo.magnification", "age_min_years", "age_max_years"),
           ("demo.magnification", "magnification_min_pct", "magnification_max_pct"),
           ("demo.geometry", "age_min_years", "age_max_years"),
           ("demo.geometry", "bmi_min", "bmi_max")]


def cohort_column_problems(cfg: dict, columns) -> list[str]:
    """Columns named by config ``cohort`` that the geometry stage's cohort table does not have."""
    from rtsa.geometry import targets

    columns = set(columns)
    refs = [("cohort.outcome", [cfg["outcome"]])]
    refs += [(f"cohort.{k}", list(cfg[k])) for k in ("descriptive", "pearson", "correlation_matrix")]
    refs += [(f"cohort.ttests.{n}.column", [t["column"]]) for n, t in cfg["ttests"].items()]
    refs += [(f"cohort.anova.{n}.column", [a["column"]]) for n, a in cfg["anova"].items()]
    out = []
    for key, names in refs:
        bad = [c for c in names if c not in columns]
        if bad:
            out.append(f"config {key}: {', '.join(map(repr, bad))} is not a column of {targets.COHORT} "
                       f"(columns: {', '.join(sorted(columns))})")
    return out


def cross_problems(config: dict) -> list[str]:
    """What a schema cannot express (module doc), one line per problem (empty = fine)."""
    from rtsa.geometry import COHORT_COLUMNS

    out: list[str] = []
    for key, n, empty in RANGES:
        _range(out, key, _get(config, key), n=n, allow_empty=empty)
    for section, lo, hi in MIN_MAX:
        node = _get(config, section)
        if node[lo] >= node[hi]:
            out.append(f"config {section}.{lo} = {node[lo]!r} must be below {section}.{hi} = {node[hi]!r}")
    for key in ("surgery.safe_zone.prolongation_mm", "surgery.safe_zone.lateral_mm"):
        g = _get(config, key)
        if g["stop"] < g["start"]:
            out.append(f"config {key}: stop {g['stop']!r} is below start {g['start']!r}")
    out += cohort_column_problems(config["cohort"], COHORT_COLUMNS)
    return out


def stage_targets() -> list:
    """The targets module of every stage package of rtsa that has one (rtsa.<stage>.targets), by name."""
    import rtsa

    names = sorted(m.name for m in pkgutil.iter_modules(rtsa.__path__) if m.ispkg)
    return [importlib.import_module(f"rtsa.{n}.targets") for n in names
            if importlib.util.find_spec(f"rtsa.{n}.targets") is not None]


def stage_problems(config: dict) -> list[str]:
    """The problems every stage finds with its part of the config: the ``config_problems(config)``
    of each targets module that defines one (a stage that does not run finds none)."""
    return [line for targets in stage_targets() if hasattr(targets, "config_problems")
            for line in targets.config_problems(config)]


def check_config(config: dict, schema_dir: str | Path) -> None:
    """The whole check at start (module doc): the schemas of ``schema_dir`` (an absent section is
    validated as empty, so that its schema names the keys it lacks), then the cross-checks and
    every stage's problems; the first failing schema, or every other problem, as a ConfigError."""
    for path, keys in schema_sections(schema_dir):
        node = config
        for key in keys:
            node = node.setdefault(key, {})
        validate_node(node, path, ".".join(keys))
    out = cross_problems(config) + stage_problems(config)
    if out:
        raise ConfigError("invalid configuration:\n" + "\n".join(out))
