"""File names and targets of the magnification stage (workflow/rules/magnification.smk)."""

from __future__ import annotations

from pathlib import Path

from rtsa import source

DIR = "results/magnification"
PER_IMAGE = f"{DIR}/per_image.tsv"
EXCLUSIONS = f"{DIR}/exclusions.tsv"
COHORT = f"{DIR}/cohort.tsv"
ICC = f"{DIR}/icc.tsv"
STATISTICS = f"{DIR}/statistics.tsv"
FIT_LINES = f"{DIR}/fit_lines.tsv"
VALIDATION = f"{DIR}/validation.tsv"
VALIDATION_CONDITIONS = f"{DIR}/validation_conditions.tsv"  # the automatic reading by imaging condition (demo)
AUTOREAD = f"{DIR}/autoread.tsv"  # the detector's result per image (read or refused, why)
AUTO_ANNOTATIONS = f"{DIR}/auto_annotations"  # <image_id>/<auto_observer>.csv of the images read
AGREEMENT_AUTO = f"{DIR}/agreement_auto.tsv"  # ICC and Bland-Altman of the automatic reading


def inputs(config) -> dict[str, str]:
    """Sheet, image folder and annotation folder of the study. Raises FileNotFoundError naming a
    configured path that is missing."""
    if source.uses_demo(config, "magnification"):
        return {"sheet": source.DEMO_MAGNIFICATION_SHEET, "images": source.DEMO_MAGNIFICATION_DICOM,
                "annotations": source.DEMO_MAGNIFICATION_ANNOTATIONS}
    sheet = Path(source.data_path(config, "magnification", "sheet"))
    images = source.data_path(config, "magnification", "images_dir") or str(sheet.parent)
    annotations = source.data_path(config, "magnification", "annotations_dir") or str(sheet.parent / "annotations")
    for what, path in (("sheet", sheet), ("images_dir", images), ("annotations_dir", annotations)):
        if not Path(path).exists():
            raise FileNotFoundError(f"config data.magnification.{what}: {path} does not exist")
    return {"sheet": str(sheet), "images": images, "annotations": annotations}


def images_root(config, sheet: str, images: str) -> str:
    """The folder the sheet's ``file`` column is relative to: the demo sheet's own folder, or the
    configured image folder."""
    return str(Path(sheet).parent) if source.uses_demo(config, "magnification") else images


def outputs(config) -> list[str]:
    """The stage's tables in `all` (the validation against the ground truth on the demo only)."""
    out = [PER_IMAGE, COHORT, EXCLUSIONS, ICC, STATISTICS, AUTOREAD, AGREEMENT_AUTO]
    return out + ([VALIDATION, VALIDATION_CONDITIONS] if source.uses_demo(config, "magnification") else [])
