"""Write the example study folder studies/template/ (docs/own-study.md) deterministically.

Everything comes from the demo generator, made small, in the formats of a real study
(docs/data-formats.md); the generator's ground truth is not written into the study.

* magnification (rtsa.demo.generate_magnification): 6 radiographs of 640 x 800 pixels, JPEG-LS
  lossless, read by one observer (the main observer's annotation CSVs only);
* geometry (rtsa.demo.generate_geometry, analytic anatomy): 4 operated shoulders, each an STL of
  the humerus (the CT series the generator writes, segmented and reduced to 3000 nodes with the
  workflow's own rtsa.geometry.mesh.ct_to_mesh), pre- and postoperative films (2x2 binned
  again: 550 x 450 pixels of 0.544 mm, JPEG-LS) and their Fiji tracings.

No musculoskeletal model (data.msk.model_dir: ""). Run from the checkout:

    .venv/bin/python tools/make_template_study.py [--out studies/template]

It replaces the folder's data (radiographs.tsv, dicom/, annotations/, shoulders.tsv,
shoulders/) and keeps its study.yaml.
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
SHOULDERS = ["G01", "G02", "G04", "G05"]  # three concentric glenospheres, one eccentric; women and a man
STL_NODES = 3000


def template_config() -> dict:
    """The demo generator's magnification settings for the template: config/config.yaml's, made small."""
    config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    cfg = copy.deepcopy(config["demo"]["magnification"])
    cfg.update(n_images=N_IMAGES, n_rotation_flagged=0, n_missing_spacing=0, n_independent_images=2,
               n_independent_observers=2, rows=640, columns=800, only_images=[])
    cfg["films"] = {**cfg["films"], "encodings": {"jpeg_ls": 1.0}, "field": {"full": 1.0},
                    "unreadable": {k: 0 for k in cfg["films"]["unreadable"]}}
    return cfg, float(config["demo"]["geometry"]["edge_click_sd_mm"])


def geometry_config() -> dict:
    """The demo generator's geometry settings for the template: 4 shoulders, films binned to 0.544 mm."""
    config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    cfg = copy.deepcopy(config["demo"]["geometry"])
    cfg.update(anatomy="analytic", only_shoulders=SHOULDERS, rows=550, columns=450,
               pixel_spacing_mm=2 * cfg["pixel_spacing_mm"], imager_pixel_spacing_mm=2 * cfg["imager_pixel_spacing_mm"])
    return cfg, float(config["geometry"]["bone_threshold_hu"])


def write_shoulders(out: Path) -> None:
    """The geometry study: shoulders.tsv and shoulders/<id>/{humerus.stl, preop.dcm, postop.dcm, *.csv}."""
    import pandas as pd

    from rtsa.demo.generate import generate_geometry
    from rtsa.demo.writers import encode
    from rtsa.geometry.mesh import ct_to_mesh
    from rtsa.io.ct import read_ct_series, write_stl

    cfg, threshold = geometry_config()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        paths = generate_geometry(cfg, SEED, tmp)
        sheet = pd.read_csv(paths["sheet"], sep="\t", dtype=str, keep_default_na=False)
        sheet = sheet[sheet["shoulder_id"].isin(SHOULDERS)].reset_index(drop=True)
        for i, row in sheet.iterrows():
            src, dest = tmp / "shoulders" / row["shoulder_id"], out / "shoulders" / row["shoulder_id"]
            dest.mkdir(parents=True, exist_ok=True)
            write_stl(ct_to_mesh(read_ct_series(tmp / row["ct"]), threshold, STL_NODES), dest / "humerus.stl")
            for name in ("preop.dcm", "postop.dcm", "preop.csv", "postop.csv"):
                shutil.copy2(src / name, dest / name)
                if name.endswith(".dcm"):
                    encode(dest / name, "jpeg_ls")
            sheet.loc[i, "ct"] = f"shoulders/{row['shoulder_id']}/humerus.stl"
        sheet.to_csv(out / "shoulders.tsv", sep="\t", index=False)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(ROOT / "studies" / "template"))
    out = Path(parser.parse_args().out)
    cfg, click_sd = template_config()
    with tempfile.TemporaryDirectory() as tmp:
        paths = generate_magnification(cfg, SEED, tmp, edge_click_sd_mm=click_sd)
        tmp = Path(tmp)
        out.mkdir(parents=True, exist_ok=True)
        for name in ("radiographs.tsv", "dicom", "annotations", "shoulders.tsv", "shoulders"):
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
    write_shoulders(out)
    size = sum(p.stat().st_size for p in out.rglob("*") if p.is_file() and "results" not in p.parts)
    print(f"{out}: {N_IMAGES} radiographs, {len(SHOULDERS)} shoulders, {size / 1e6:.1f} MB")


if __name__ == "__main__":
    main()
