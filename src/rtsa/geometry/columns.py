"""The column names of the geometry stage's sheet and tables, without the method's imports
(the workflow's config check reads them when Snakemake parses the workflow)."""

from __future__ import annotations

# outputs of the method per shoulder [mm] (rtsa.geometry.shoulder.measure_shoulder "results")
OUTPUT_COLUMNS = ["cor_medial_mm", "cor_inferior_mm", "prolongation_axial_mm", "prolongation_lateral_mm",
                  "prolongation_total_mm", "change_medial_mm", "change_inferior_mm", "change_total_mm"]
SHEET_COLUMNS = ["shoulder_id", "patient_id", "side", "sex", "age_years", "height_cm", "weight_kg", "indication",
                 "surgeon", "glenosphere", "ct", "preop_radiograph", "postop_radiograph", "preop_segmentation",
                 "postop_segmentation"]
COVARIATES = ["shoulder_id", "patient_id", "side", "sex", "age_years", "height_cm", "weight_kg", "bmi_kg_m2",
              "indication", "surgeon", "glenosphere"]
#: the indications a shoulder sheet may name (in this order the demo generator draws them)
INDICATIONS = ("CTA", "OA", "PTD", "RA", "OCD", "PA")
FIT_COLUMNS = ["magnification_preop_pct", "magnification_postop_pct", "clavicle_ratio", "iou_preop", "iou_postop",
               "iou_clavicle"]
# the postoperative fit's cut (resection_rule fitted; empty otherwise): level below the head centre
# along its normal [mm], its turn from the estimated neck axis [deg] (rtsa.geometry.cut)
CUT_COLUMNS = ["cut_below_centre_mm", "cut_angle_deg"]
COHORT_COLUMNS = COVARIATES + OUTPUT_COLUMNS + FIT_COLUMNS + CUT_COLUMNS  # the columns of results/geometry/cohort.tsv
