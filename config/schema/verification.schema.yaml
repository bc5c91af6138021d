$schema: "https://json-schema.org/draft/2020-12/schema"
title: verification of the geometry method by virtual surgery (stage 3, thesis 4.2.11)
description: "Validates config[verification]: the seeded draw of shoulders for Tab. 2 (docs/verification.md). The method itself runs with the geometry stage's settings (config[geometry]) and virtual_surgery switched on, cut by virtual_cut."
type: object
additionalProperties: false
properties:
  n_shoulders:
    type: integer
    minimum: 1
    description: "Number of included shoulders of the geometry sheet drawn for the virtual surgeries [shoulders] (thesis 5)."
  seed:
    type: integer
    minimum: 0
    description: "Seed of numpy.random.default_rng for the draw (shoulders sorted by id, drawn without replacement)."
  virtual_cut:
    type: string
    enum: [model_margin, neck_line]
    description: "The virtual osteotomy of the preoperative humerus contour (rtsa.geometry.shoulder.virtual_postop): model_margin = a straight line through the articular margin of the model the postoperative fit uses (config geometry.resection_rule), projected with the fitted preoperative pose (rtsa.verification.virtual_surgery.margin_cut); neck_line = a fixed line normal to a neck axis (neck_resection_depth, neck_shaft_angle_deg), the thesis's description. docs/verification.md says which is the default and why."
  neck_resection_depth:
    type: number
    minimum: -1
    maximum: 1
    description: "neck_line: the cut this far from the fitted head centre along the neck axis towards the shaft [head radii] (negative: towards the articular surface)."
  neck_shaft_angle_deg:
    type: number
    exclusiveMinimum: 90
    exclusiveMaximum: 180
    description: "neck_line: the neck axis at this angle from the fitted humeral axis (distal), towards medial [deg]."
  margin_outline_tolerance_mm:
    type: number
    exclusiveMinimum: 0
    description: "model_margin: the part of the resected model's outline (convex hull, fitted view) more than this inside the full model's outline and within the head's circle is the cut across the removed articular surface; the line is fitted to its longest run [mm]."
  published_mean_mm:
    type: object
    additionalProperties: false
    required: [inferior_shift, medial_shift, d_T]
    description: "The thesis's Tab. 2 means over its five virtual surgeries [mm], shown in the document beside this run's means (a published value, never a target)."
    properties:
      inferior_shift: {type: number, description: "Mean inferior shift of the COR [mm] (negative: superior)."}
      medial_shift: {type: number, description: "Mean medial shift of the COR [mm]."}
      d_T: {type: number, description: "Mean total change d_T [mm]."}
required: [n_shoulders, seed, virtual_cut, neck_resection_depth, neck_shaft_angle_deg, margin_outline_tolerance_mm, published_mean_mm]
