$schema: "https://json-schema.org/draft/2020-12/schema"
title: data.geometry
description: Raw data of a real geometry study; an empty sheet selects the generated demo cohort.
type: object
additionalProperties: false
required: [sheet, root]
properties:
  sheet:
    type: string
    description: "Path of shoulders.tsv (shoulder_id, patient_id, side, sex, age_years, height_cm, weight_kg, [bmi_kg_m2], indication, surgeon, glenosphere, ct, preop_radiograph, postop_radiograph, preop_segmentation, postop_segmentation, [exclude, exclusion_reason]); empty = demo."
  root:
    type: string
    description: "Folder the sheet's file columns are relative to; empty = the sheet's folder."
  demo:
    type: boolean
    description: "(optional, default false) In a study folder (study.yaml) with no sheet: true runs this stage (and verification, cohort statistics, uncertainty) on the generated demo, false leaves them out of the run and the document. Outside a study an empty sheet always selects the demo."
