"""The names the musculoskeletal stages speak in, written once: the four Hill-type muscle models,
the three motions of the trials, the two modes of a joint-load analysis, and what the tables,
sentences and figures call them (labels and colours keyed by the names).

Everything that names a model, a motion or a mode imports it from here (the msk and surgery
packages, their targets modules, the figures); the config schemas (config/schema/msk.schema.yaml,
surgery.schema.yaml) list the same names in their enums, and tests/test_architecture.py checks that
they agree. Imports nothing, so that the targets modules and the Snakefile read it for free.
"""

from __future__ import annotations

# --------------------------------------------------------------------------- muscle models (thesis 4.4)
#: the four Hill-type muscle models, in the thesis's order (Fig. 64-67)
MODELS = ("haeufle", "thelen", "mclean", "geyer")
#: in the figures' legends: the model and its publication
MODEL_LABELS = {"haeufle": "Haeufle 2014", "thelen": "Thelen 2003", "mclean": "McLean 2003", "geyer": "Geyer 2003/2010"}
#: in sentences ("Thelen's peak")
MODEL_NAMES = {"haeufle": "Haeufle", "thelen": "Thelen", "mclean": "McLean", "geyer": "Geyer"}
#: one colour per model, the same in every figure
MODEL_COLOURS = {"haeufle": "#1f4e79", "thelen": "#c0504d", "mclean": "#4f8a3c", "geyer": "#e69f00"}

# --------------------------------------------------------------------------- motions (thesis 4.3, Tab. 8)
#: the motions of the trials (config msk.trials maps each trial to one)
MOTIONS = ("abduction", "flexion", "shrug")
ABDUCTION, FLEXION, SHRUG = MOTIONS

# --------------------------------------------------------------------------- modes (thesis 4.5)
#: the two analyses of a trial: the muscles activated to balance the arm, or passive forces only
MODES = ("active", "passive")
ACTIVE, PASSIVE = MODES
#: the line style of a mode in the figures
MODE_LINESTYLES = {"active": "-", "passive": "--"}
