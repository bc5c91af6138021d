$schema: "https://json-schema.org/draft/2020-12/schema"
title: sensitivity analysis of the geometry method (stage 3, thesis 4.2.12, Tab. 3-7)
description: "Validates config[sensitivity]: the seeded draw of shoulders and the variation grid of each analysis; every other setting is the geometry stage's (config[geometry]). See docs/verification.md."
type: object
additionalProperties: false
definitions:
  grid:
    type: array
    minItems: 1
    items: {type: number, exclusiveMinimum: 0}
properties:
  n_shoulders:
    type: integer
    minimum: 1
    description: "Number of included shoulders of the geometry sheet drawn for the analysis [shoulders] (thesis 3)."
  seed:
    type: integer
    minimum: 0
    description: "Seed of numpy.random.default_rng for the draw (shoulders sorted by id, drawn without replacement)."
  analyses:
    type: array
    items: {type: string, enum: [rotation, magnification, ratio, sphere_area, nodes, resection]}
    uniqueItems: true
    description: "Analyses that `all` builds (each has its table and figure rule regardless)."
  cache_scans:
    type: boolean
    description: "Reuse a humerus scan within a job when its inputs are byte-identical (same results, less time)."
  grids:
    type: object
    additionalProperties: false
    required: [rotation, magnification, ratio, sphere_area, nodes, resection]
    properties:
      rotation:
        $ref: "#/definitions/grid"
        description: "Tab. 3 - number of rotation increments to the full circle [-]; each must divide 360 deg."
      magnification:
        $ref: "#/definitions/grid"
        description: "Tab. 4 - fixed humerus magnification as contour scale 100/(1 + M/100) [%], for both radiographs."
      ratio:
        $ref: "#/definitions/grid"
        description: "Tab. 5 - fixed preop-postop (clavicle) mutual magnification [%]."
      sphere_area:
        $ref: "#/definitions/grid"
        description: "Tab. 6 - sphere-fit area as vertical distance from the top of the humeral head [mm]."
      nodes:
        $ref: "#/definitions/grid"
        description: "Tab. 7 - node count of the decimated humerus mesh [-]."
      resection:
        $ref: "#/definitions/grid"
        description: "Beyond the thesis - articular tolerance of the resected postoperative model, geometry.articular_tolerance_mm [mm]."
required: [n_shoulders, seed, analyses, cache_scans, grids]
