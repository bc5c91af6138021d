"""Stage 2: per-shoulder geometry (thesis 4.2.3-4.2.10). A shoulder's CT series becomes a
humerus mesh, its sphere and axis and rotated projections; the pre- and postoperative
radiographs' contours are fitted to them and to each other, and the method returns the shift of
the centre of rotation, the humerus prolongation and their sum (:func:`measure_shoulder`, one
sheet row :func:`run_shoulder`); the cohort's tables follow from the per-shoulder results. The
verification and uncertainty stages repeat the method with its public parts: the humerus model,
the preoperative fit and its magnifications, and the two levels of the fit cache
(:func:`shared_fits`, :func:`shared_scans`); all of them run it as one :class:`GeometryRun` of the
config. File names and targets: :mod:`rtsa.geometry.targets`.
"""

from rtsa.exports import MODULE, public

__all__, __getattr__, __dir__ = public(__name__, {
    "targets": (MODULE,),
    "run": ("GeometryRun", "geometry_run"),
    "columns": ("COHORT_COLUMNS", "INDICATIONS", "OUTPUT_COLUMNS", "SHEET_COLUMNS"),
    "pipeline": ("checked_sheet", "cohort_tables", "compare_search", "ct_series_of", "job_arguments", "load_humerus",
                 "load_radiograph", "load_shoulder", "radiograph_kwargs", "read_shoulder_sheet", "run_shoulder",
                 "settings_from_config", "validation_by_condition", "validation_table", "VALIDATION_GROUPS"),
    "shoulder": ("GeometrySettings", "HumerusModel", "RadiographInput", "fit_preop", "humerus_model",
                 "measure_shoulder", "resection", "scanned_magnifications", "virtual_postop"),
    "fitting": ("magnification_values", "shared_fits", "shared_scans"),
    "mesh": ("ct_surface", "decimate", "reduced"),
    "parallax": ("films_of", "measure_with_parallax"),
    "projection": ("project",),
    "sphere": ("fit_sphere",),
})
