"""Write the example study folder studies/template/ (docs/own-study.md) deterministically.

The films and clicks come from the demo generator (rtsa.demo.generate_magnification) with a small
configuration: 6 radiographs of 640 x 800 pixels, JPEG-LS lossless, read by one observer (the
main observer's annotation CSVs; the generator's independent observers and its ground truth are
not written into the study). The study is the magnification stage only: no shoulders (the
geometry stage and the stages built on it are absent from its document) and no musculoskeletal
model (data.msk.model_dir: ""). Run from the checkout:

    .venv/bin/python tools/make_template_study.py [--out studies/template]

It replaces the folder's radiographs.tsv, dicom/ and annotations/ and keeps its study.yaml.
"""

from __future__ import annotations

import argparse
import copy
import shutil
import tempfile
from pathlib import Path

import yaml

from rtsa.demo.generate import generate_magnification

ROOT = Path(__file__).resolve().parents[1]
N_IMAGES = 6
SEED = 20250101


def template_config() -> dict:
    """The demo generator's magnification settings for the template: config/config.yaml's, made small."""
    config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    cfg = copy.deepcopy(config["demo"]["magnification"])
    cfg.update(n_images=N_IMAGES, n_rotation_flagged=0, n_missing_spacing=0, n_independent_images=2,
               n_independent_observers=2, rows=640, columns=800, only_images=[])
    cfg["films"] = {**cfg["films"], "encodings": {"jpeg_ls": 1.0}, "field": {"full": 1.0},
                    "unreadable": {k: 0 for k in cfg["films"]["unreadable"]}}
    return cfg, float(config["demo"]["geometry"]["edge_click_sd_mm"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(ROOT / "studies" / "template"))
    out = Path(parser.parse_args().out)
    cfg, click_sd = template_config()
    with tempfile.TemporaryDirectory() as tmp:
        paths = generate_magnification(cfg, SEED, tmp, edge_click_sd_mm=click_sd)
        tmp = Path(tmp)
        out.mkdir(parents=True, exist_ok=True)
        for name in ("radiographs.tsv", "dicom", "annotations"):
            target = out / name
            if target.is_dir():
                shutil.rmtree(target)
            elif target.exists():
                target.unlink()
        shutil.copy2(paths["sheet"] if "sheet" in paths else tmp / "radiographs.tsv", out / "radiographs.tsv")
        shutil.copytree(tmp / "dicom", out / "dicom")
        # one observer: the main observer's readings only
        for csv in sorted((tmp / "annotations").glob("*/main.csv")):
            (out / "annotations" / csv.parent.name).mkdir(parents=True, exist_ok=True)
            shutil.copy2(csv, out / "annotations" / csv.parent.name / "main.csv")
    size = sum(p.stat().st_size for p in out.rglob("*") if p.is_file())
    print(f"{out}: {N_IMAGES} radiographs, {size / 1e6:.1f} MB")


if __name__ == "__main__":
    main()
