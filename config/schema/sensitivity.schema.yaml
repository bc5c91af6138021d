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
    description: "Reuse a humerus scan, clavicle fit or contour fit within a job when its inputs are byte-identical (same results, less time)."
  grids:
    type: object
    additionalProperties: false
    required: [rotation, magnification, ratio, sphere_area, nodes, resection, centring]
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
      centring:
        type: array
        minItems: 1
        items: {type: number, minimum: 0}
        description: "Beyond the thesis, demo only (reads the ground truth) - distance of the postoperative film's joint from the preoperative film's centring, point-source demo films [mm] (target `centring`, docs/verification.md)."
  centring_direction:
    type: array
    items: {type: number}
    minItems: 2
    maxItems: 2
    description: "Image (x, y) direction of the centring difference of sensitivity.grids.centring (normalised; must not be zero) [-]."
  centring_in_document:
    type: boolean
    description: "true: `all` builds the centring analysis (demo only) and the document has its chapter; false: only the target `centring`."
required: [n_shoulders, seed, analyses, cache_scans, grids, centring_direction, centring_in_document]
