"""Stage 5: muscle geometry from the OpenSim shoulder model, four Hill-type muscle models, the
quasi-static muscle redundancy and the glenohumeral joint load (thesis 4.3-4.5, 5.3-5.4). A
model state (the model file and its edits, :class:`ModelState`) is exported per trial
(:func:`export_state_trial`), and the load of every muscle model is solved on it
(:func:`solve_load`); Tab. 8-10, the force-length curves and the published findings follow.
This stage defines no model edit: the stages above it register theirs (:func:`register_edit`),
and the findings tables of both chapters share :class:`Finding` and its helpers. It imports no
later stage. File names: :mod:`rtsa.msk.targets` (with the stage switch ``msk_enabled``); the
names of the models, motions and modes, with their labels and colours: :mod:`rtsa.msk.vocabulary`."""

from rtsa.exports import MODULE, public

__all__, __getattr__, __dir__ = public(__name__, {
    "targets": (MODULE,),
    "vocabulary": (MODULE, "ABDUCTION", "ACTIVE", "FLEXION", "MODELS", "MODEL_COLOURS", "MODEL_LABELS", "MODEL_NAMES",
                   "MODES", "MODE_LINESTYLES", "MOTIONS", "PASSIVE", "SHRUG"),
    "states": ("ModelState", "register_edit"),
    "paths": ("Poser", "export_state_trial", "export_trial", "x_values"),
    "io": ("load_geometry", "read_mot", "save_geometry"),
    "osim": ("coordinate_values", "load_model"),
    "stage": ("MUSCLE_PARAMETER_SOURCES", "X_COLUMN", "feasibility", "force_length_curves", "load_summary",
              "motions_table", "muscle_parameters", "percent_body_weight", "segment_parameters", "solve_load"),
    "opensim_compare": ("comparison_study",),
    "variants": ("solve_variants",),
    "published": ("FINDING_COLUMNS", "Finding", "LoadText", "REASON_FLEXION", "REASON_QUALITATIVE", "agrees", "approx",
                  "approx_note", "msk_rows"),
})
