"""The patients stage: each measured shoulder's own biomechanics. The surgery stage's RTSA edits
(the same removed muscles) are applied with the shoulder's own COR shift and humerus
prolongation from the geometry stage (:func:`solve_patient`, one job per shoulder), solved at the
safe zone's postures with the surgery stage's muscle model; the anatomical load of the grid's
reference is the yardstick (:func:`loads_table`: inside or outside the safe zone), and the
cohort-mean grid interpolated at each shoulder's prolongation is checked against the exact solve
(:func:`exact_vs_grid`). It builds on the geometry, msk and surgery stages. File names:
:mod:`rtsa.patients.targets`."""

from rtsa.exports import MODULE, public

__all__, __getattr__, __dir__ = public(__name__, {
    "targets": (MODULE,),
    "solve": ("patient_parameters", "patient_state", "solve_patient", "state_name"),
    "tables": ("exact_vs_grid", "grid_interpolator", "loads_table", "shortcut_sentence", "summary_table"),
    "interval": ("corner_interval", "corners", "geometry_box"),
    "cards": ("card_html", "links_text", "write_cards"),
    "chapter": ("OUTCOME", "outside_sentence", "sentences_table", "statistics_table"),
})
