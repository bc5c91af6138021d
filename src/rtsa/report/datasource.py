"""What the document's numbers were computed from, stated on its title page and at the start of
each chapter: the generated demo cohort (synthetic, with a known truth) or the study's own sheet
with its SHA-256, and for the musculoskeletal chapters the OpenSim model.

The statements are made from the config (:mod:`rtsa.source` says which data section a stage reads
and whether it is the demo's), so a run on real data never calls its data "demo" and a run on the
demo always does.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from rtsa import source
from rtsa.report.provenance import sha256_file

#: chapter id -> the data sections it reads (the stages' own, :data:`rtsa.source.STAGE_DATA`; the
#: musculoskeletal chapters read the OpenSim model and, for the RTSA state, the cohort's means)
MSK = "msk"
SECTION_NAMES = {"magnification": "radiographs and observers' annotations",
                 "geometry": "CT series, segmentations and patient sheet"}


def chapter_sections(config: Mapping) -> dict[str, tuple[str, ...]]:
    """Chapter id -> the data sections (``magnification``, ``geometry``, ``msk``) its numbers come from."""
    out = {stage: tuple(sections) for stage, sections in source.STAGE_DATA.items()}
    out["msk"] = (MSK,)
    par = config.get("surgery", {}).get("parameters", {})
    from_cohort = par.get("source", "fixed") != "fixed" and source.stage_runs(config, "cohort")
    out["surgery"] = (MSK, "geometry") if from_cohort else (MSK,)
    return out


def section_statement(config: Mapping, section: str, root: str | Path = ".") -> str:
    """One data section's source in words: the demo's, the study's sheet with its checksum, or
    the OpenSim model."""
    root = Path(root)
    if section == MSK:
        d = config["data"]["msk"]
        where = Path(d["model_dir"]) / d["model_file"] if d.get("model_dir") else None
        shown = _shown(where, root) if where is not None else "(none configured)"
        return (f"musculoskeletal model: the OpenSim shoulder model {shown} and its recorded trials "
                f"(data.msk, third-party data of one subject, CC BY 4.0), not the cohort's patients")
    what = SECTION_NAMES.get(section, section)
    if source.uses_demo(config, section):
        return (f"{what}: the generated demo cohort with known truth (synthetic data drawn by the "
                f"workflow's generator, seed {config['demo']['seed']}, because data.{section}.sheet is "
                f"empty; the truth is kept apart and read only by the validations): its numbers are the "
                f"synthetic demo's, not clinical findings")
    sheet = Path(source.data_path(config, section, "sheet"))
    full = sheet if sheet.is_absolute() else root / sheet
    digest = sha256_file(full) if full.is_file() else "file not found"
    return f"{what}: the study's sheet {_shown(sheet, root)} (SHA-256 {digest})"


def _shown(path: Path, root: Path) -> str:
    """A path as the document shows it: relative to the working directory where it lies below it,
    else its name alone (no machine's absolute path)."""
    path = Path(path)
    if not path.is_absolute():
        return path.as_posix()
    try:
        return path.resolve().relative_to(root.resolve()).as_posix()
    except ValueError:
        return f"…/{path.name}"


def statements(config: Mapping, root: str | Path = ".") -> dict:
    """``{"title": [statement per section], "chapters": {chapter id: "Data of this chapter: ..."}}``
    (both empty for a config without data sections, a test's minimal one)."""
    if "data" not in config:
        return {"title": [], "chapters": {}}
    sections = chapter_sections(config)
    used = [s for s in ("magnification", "geometry") if source.section_runs(config, s)]
    if config["data"].get("msk", {}).get("model_dir"):
        used.append(MSK)
    said = {s: section_statement(config, s, root) for s in used}
    chapters = {}
    for chapter, secs in sections.items():
        parts = [("the RTSA state's centre-of-rotation shift and prolongation are the cohort's means, from the "
                  + said[s]) if chapter == "surgery" and s == "geometry" else said[s] for s in secs if s in said]
        if parts:
            chapters[chapter] = "Data of this chapter: " + "; ".join(parts) + "."
    return {"title": [said[s] for s in used], "chapters": chapters}
