"""Stage 1: radiographic magnification from DICOM and edge annotations (thesis 4.1, 5.1). Each
observer's clicks on the two edges of the implant's sphere give its diameter on the film and,
against the true diameter, the magnification of that radiograph (:func:`measure_study`, the
cohort table :func:`cohort_table`); the study's statistics, the observers' ICC and the
agreement of the automatic edge reading (:func:`autoread_study`) follow. The geometry stage
reads the observed range as its magnification scan. File names: :mod:`rtsa.magnification.targets`.
"""

from rtsa.exports import MODULE, public

__all__, __getattr__, __dir__ = public(__name__, {
    "targets": (MODULE,),
    "measure": ("cohort_table", "edge_diameter", "measure_study"),
    "statistics": ("auto_agreement_table", "conditions_table", "icc_table", "study_statistics", "validation_table"),
    "autoread": ("AutoreadSettings", "autoread_study"),
    "annotations": ("read_edge_annotation", "write_edge_annotation"),
})
