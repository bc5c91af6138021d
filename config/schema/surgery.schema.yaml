$schema: "https://json-schema.org/draft/2020-12/schema"
title: surgery - virtual RTSA and the safe zone of humerus prolongation (stage 6)
description: "Validates config[surgery] (thesis 4.6, 5.5-5.6; docs/surgery.md)."
type: object
additionalProperties: false
definitions:
  mm: {type: number, description: "[mm]"}
  range:
    type: object
    additionalProperties: false
    required: [start, stop, step]
    properties:
      start: {type: number, description: "First grid value [mm]."}
      stop: {type: number, description: "Last grid value, inclusive when reached by whole steps [mm]."}
      step: {type: number, exclusiveMinimum: 0, description: "Grid step [mm]."}
  trial: {type: string, description: "A trial id of config msk.trials."}
required: [parameters, removed_muscles, cor_carry_wraps, model, comparison_trials, safe_zone, fig107]
properties:
  parameters:
    type: object
    additionalProperties: false
    description: "The RTSA state's COR shift and humerus displacement."
    required: [source, statistics, fixed]
    properties:
      source:
        type: string
        enum: [auto, cohort, fixed]
        description: "auto: cohort means from `statistics` if that file exists or a rule of the workflow makes it, else `fixed`; cohort: the statistics file is required; fixed: always `fixed`. The source used is written to results/surgery/states.tsv (parameter_source)."
      statistics:
        type: string
        description: "Cohort statistics table (rows name = descriptive, groups = all, column estimate = mean)."
      fixed:
        type: object
        additionalProperties: false
        required: [cor_medial_mm, cor_inferior_mm, prolongation_axial_mm, prolongation_lateral_mm]
        description: "Fixed values [mm] (config.yaml: the thesis's cohort means)."
        properties:
          cor_medial_mm: {type: number, description: "Medial shift of the COR [mm], + = medial."}
          cor_inferior_mm: {type: number, description: "Inferior shift of the COR [mm], + = inferior."}
          prolongation_axial_mm: {type: number, description: "Humerus displacement along its axis [mm], + = distal (prolongation)."}
          prolongation_lateral_mm: {type: number, description: "Humerus displacement perpendicular to its axis [mm], + = lateral."}
  removed_muscles:
    type: array
    items: {type: string}
    description: "Muscle paths removed in the no_rc, RTSA and grid states (model names)."
  cor_carry_wraps:
    type: array
    items: {type: string}
    description: "Wrap objects of the scapula moved together with the COR shift."
  model:
    type: string
    enum: [haeufle, thelen, mclean, geyer]
    description: "Muscle model of the comparisons and of the safe zone."
  comparison_trials:
    type: object
    additionalProperties: false
    required: [abduction, flexion, shrug]
    description: "Trial per motion of Fig. 91-100."
    properties:
      abduction: {$ref: "#/definitions/trial"}
      flexion: {$ref: "#/definitions/trial"}
      shrug: {$ref: "#/definitions/trial"}
  safe_zone:
    type: object
    additionalProperties: false
    required: [trials, prolongation_mm, lateral_mm, angles_deg, angle_tolerance_deg, contour_levels]
    properties:
      trials:
        type: object
        additionalProperties: false
        minProperties: 1
        description: "Trial per motion of the grid (abduction and/or flexion)."
        properties:
          abduction: {$ref: "#/definitions/trial"}
          flexion: {$ref: "#/definitions/trial"}
      prolongation_mm: {$ref: "#/definitions/range", description: "Humerus prolongation grid [mm]."}
      lateral_mm: {$ref: "#/definitions/range", description: "Lateralisation grid [mm], negative = medial; must contain 0."}
      angles_deg:
        type: array
        items: {type: number}
        minItems: 1
        description: "Elevation angles of the grid [deg] (x axis of msk.x_axis for the motion)."
      angle_tolerance_deg:
        type: number
        minimum: 0
        description: "An angle above the raising phase's maximum by less than this is evaluated at the maximum [deg]."
      contour_levels:
        type: integer
        minimum: 2
        description: "Filled contour levels of Fig. 101-106."
  fig107:
    type: object
    additionalProperties: false
    required: [prolongations_mm, lateral_mm]
    properties:
      prolongations_mm:
        type: array
        minItems: 2
        maxItems: 2
        items:
          anyOf:
            - {type: number}
            - {type: string, enum: [cohort]}
        description: "The two prolongations of Fig. 107 [mm]; `cohort` = the RTSA state's prolongation."
      lateral_mm: {type: number, description: "Lateral shift of both Fig. 107 states [mm]."}
