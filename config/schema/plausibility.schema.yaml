$schema: "https://json-schema.org/draft/2020-12/schema"
title: plausibility ranges of the input values (docs/reliability.md)
description: >
  Validates config[plausibility]: the ranges a clinician accepts for a measured or documented
  value. Outside them a reading, an image or a shoulder is a recorded exclusion naming the value
  and the range (magnification, patient sheets), or the run stops naming the file and column
  (kinematics). Each range is [low, high] with low < high (checked at start).
type: object
additionalProperties: false
definitions:
  range:
    type: array
    items: {type: number}
    minItems: 2
    maxItems: 2
required: [magnification_pct, height_cm, weight_kg, age_years, image_field_mm, coordinate_margin_deg]
properties:
  magnification_pct:
    $ref: "#/definitions/range"
    description: "Radiographic magnification of one reading [%]; outside it the reading is excluded (e.g. points exported in mm instead of pixels)."
  height_cm:
    $ref: "#/definitions/range"
    description: "Body height in the patient sheets [cm]; outside it the image or shoulder is excluded (e.g. a height in metres)."
  weight_kg:
    $ref: "#/definitions/range"
    description: "Body weight in the patient sheets [kg]."
  age_years:
    $ref: "#/definitions/range"
    description: "Age in the patient sheets [years]."
  image_field_mm:
    $ref: "#/definitions/range"
    description: "A radiograph's longer side, its pixel count times its pixel spacing [mm]; outside it the data check (target check) flags the spacing (a spacing in cm or inches, a wrong tag)."
  coordinate_margin_deg:
    type: number
    minimum: 0
    description: "Kinematics: a rotational coordinate may leave the OpenSim model's range by this much [deg]; further is an input error naming the file and column (e.g. degrees in a file whose header says inDegrees=no)."
