"""The automatic reading's error on the demo's whole films by dose, everything else fixed.

    PYTHONPATH=src .venv/bin/python tools/autoread_dose_bias.py [n_films] [dose ...]

Renders ``n_films`` (default 8) films per dose (quanta per pixel behind the arm's soft tissue;
default 1e6, i.e. almost no noise, and the demo's levels 1500, 400, 150, 60) with the demo's
renderer (rtsa.demo.shoulder_film.render_film: no bone overlap, no enhancement, the whole
detector; the same poses and magnifications at every dose), reads each with the config's settings
and prints the mean and SD of the error in percentage points of M: the part of the error that
the dose (the log of few quanta) makes.
"""

import sys

import numpy as np
import yaml

from rtsa.demo.shoulder_film import FilmConditions, render_film
from rtsa.magnification.autoread import AutoreadSettings, read_edges

cfg = yaml.safe_load(open("config/config.yaml"))
demo, settings = cfg["demo"]["magnification"], AutoreadSettings.from_config(cfg["magnification"])
n = int(sys.argv[1]) if len(sys.argv) > 1 else 8
doses = [float(d) for d in sys.argv[2:]] or [1e6, 1500.0, 400.0, 150.0, 60.0]
for dose in doses:
    errors = []
    for k in range(n):
        g = np.random.default_rng(k)
        m, angle = g.uniform(5, 20), np.radians(g.uniform(-20, 20))
        film = render_film(np.random.default_rng([3, k]), rows=demo["rows"], cols=demo["columns"],
                           spacing_mm=demo["pixel_spacing_mm"], imager_spacing_mm=demo["imager_pixel_spacing_mm"],
                           magnification_pct=m, angle_rad=angle, click_centre=(256.3, 250.1), click_stretch_px=204.8,
                           side="LR"[k % 2], bmi=27.0, conditions=FilmConditions(dose=dose),
                           films_cfg=demo["films"], implant_cfg=demo["implant"])
        res = read_edges(film.stored.astype(np.float32), demo["pixel_spacing_mm"], settings)
        errors.append((res.diameter_px * demo["pixel_spacing_mm"] / 36.6 - 1) * 100 - m if res.status == "read" else np.nan)
    e = np.asarray(errors)
    print(f"dose {dose:g}: read {np.isfinite(e).sum()}/{n}, error mean {np.nanmean(e):+.3f}, SD {np.nanstd(e, ddof=1):.3f}, "
          f"MAE {np.nanmean(np.abs(e)):.3f} percentage points")
