$schema: "https://json-schema.org/draft/2020-12/schema"
title: each measured shoulder's own virtual RTSA (target `patients`, beyond the thesis)
description: "Validates config[patients]: the surgery stage's RTSA edits with each shoulder's own COR shift and humerus prolongation, solved at the safe zone's postures (docs/patients.md). The edits, trials, angles and muscle model are config[surgery]'s."
type: object
additionalProperties: false
properties:
  in_document:
    type: boolean
    description: "true: the target `all` builds the patients outputs and the document has their chapter; false: they are built only by `snakemake patients`."
  posture:
    type: object
    additionalProperties: false
    required: [motion, angle_deg, mode]
    description: "The posture whose predicted load change [%] the chapter's statistics test against the geometry and the cohort's variables (a motion of surgery.safe_zone.trials, an angle of its angles_deg)."
    properties:
      motion: {type: string, enum: [abduction, flexion]}
      angle_deg: {type: number}
      mode: {type: string, enum: [active, passive]}
required: [in_document, posture]
