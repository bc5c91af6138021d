"""Speed of the automatic edge reading on the demo's whole films (results/demo/magnification).

    PYTHONPATH=src .venv/bin/python tools/benchmark_autoread.py [n_films]

Reads the first ``n_films`` (default all) films of the demo sheet that are not flagged, each
once to decode it (rtsa.io.dicom.read_radiograph: the file, its transfer syntax's decoder, the
presentation pixels) and once more to time the detector alone (rtsa.magnification.autoread.
read_edges), and prints per film and in summary the wall and CPU (process) seconds of both, the
machine's CPU model (/proc/cpuinfo) and the film sizes. CPU seconds do not count the time other
processes take the cores away, so they are the figure to compare on a shared machine.
"""

import sys
import time
from pathlib import Path

import pandas as pd
import yaml

from rtsa.io import read_radiograph
from rtsa.magnification.autoread import AutoreadSettings, read_edges

ROOT = Path("results/demo/magnification")
cfg = yaml.safe_load(open("config/config.yaml"))["magnification"]
settings = AutoreadSettings.from_config(cfg)
sheet = pd.read_csv(ROOT / "radiographs.tsv", sep="\t", keep_default_na=False)
sheet = sheet[sheet.exclude != "yes"]
if len(sys.argv) > 1:
    sheet = sheet.head(int(sys.argv[1]))
cpu = next((line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name")), "?")
rows = []
for k, r in enumerate(sheet.itertuples()):
    w0, c0 = time.perf_counter(), time.process_time()
    try:
        rg = read_radiograph(ROOT / r.file, spacing_tag=cfg["spacing_tag"], fallback=cfg["spacing_fallback"],
                             device_correction=cfg["device_correction"], with_pixels=True)
    except Exception as exc:  # a film without spacing tags: not timed
        print(f"{r.image_id}: {exc}")
        continue
    w1, c1 = time.perf_counter(), time.process_time()
    res = read_edges(rg.pixels, float(rg.spacing_mm[0]), settings, seed=k)
    w2, c2 = time.perf_counter(), time.process_time()
    rows.append({"image_id": r.image_id, "shape": rg.pixels.shape, "status": res.status,
                 "decode_wall_s": w1 - w0, "decode_cpu_s": c1 - c0, "detector_wall_s": w2 - w1, "detector_cpu_s": c2 - c1})
    print(f"{r.image_id} {rg.pixels.shape}: {res.status}, decode {w1 - w0:.2f} s ({c1 - c0:.2f} CPU), "
          f"detector {w2 - w1:.2f} s ({c2 - c1:.2f} CPU)")
d = pd.DataFrame(rows)
full = d[[s == (2667, 1945) for s in d["shape"]]]
print(f"CPU: {cpu}; {len(d)} films ({len(full)} of 2667 x 1945)")
for name, g in (("all films", d), ("full-size films", full)):
    print(f"{name}: detector CPU {g.detector_cpu_s.median():.2f} s median, {g.detector_cpu_s.max():.2f} s max "
          f"(wall {g.detector_wall_s.median():.2f} / {g.detector_wall_s.max():.2f}); decode CPU "
          f"{g.decode_cpu_s.median():.2f} s median, {g.decode_cpu_s.max():.2f} max; detector + decode CPU "
          f"{(g.detector_cpu_s + g.decode_cpu_s).median():.2f} s median, {(g.detector_cpu_s + g.decode_cpu_s).max():.2f} max")
