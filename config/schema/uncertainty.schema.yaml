$schema: "https://json-schema.org/draft/2020-12/schema"
title: each shoulder's measurement uncertainty (on-demand target `uncertainty`, beyond the thesis)
description: "Validates config[uncertainty]: Monte Carlo over perturbed segmentations with warm-started refits of the geometry method (docs/uncertainty.md). The method runs with the geometry stage's settings (config[geometry])."
type: object
additionalProperties: false
properties:
  in_document:
    type: boolean
    description: "true: the target `all` builds the uncertainty outputs and the document has their chapter; false: they are built only by `snakemake uncertainty`."
  draws:
    type: integer
    minimum: 2
    description: "Perturbed segmentations refitted per shoulder [draws]; each costs about one refit (docs/uncertainty.md)."
  seed:
    type: integer
    minimum: 0
    description: "Seed of numpy.random.default_rng; each shoulder's stream is (seed, CRC-32 of its id)."
  level:
    type: number
    exclusiveMinimum: 0
    exclusiveMaximum: 1
    description: "Level of each shoulder's interval (the (1 - level)/2 and (1 + level)/2 points of its draws) and of the coverage's Clopper-Pearson intervals [-]."
  components:
    type: array
    minItems: 1
    uniqueItems: true
    items: {type: string, enum: [cor_medial_mm, cor_inferior_mm, prolongation_axial_mm, prolongation_lateral_mm,
                                 prolongation_total_mm, change_medial_mm, change_inferior_mm, change_total_mm]}
    description: "Geometry outputs given an interval [mm]; the cohort outcome (cohort.outcome) must be one of them for the t-tests across the draws."
  contour_noise_mm:
    type: number
    minimum: 0
    description: "SD of a traced humerus or clavicle outline point normal to the outline, true size [mm]; on the image it is multiplied by (1 + M/100) of the radiograph's fitted magnification."
  edge_noise_mm:
    type: [number, "null"]
    minimum: 0
    description: "SD of a click on an implant edge perpendicular to the edge, image [mm]; null = the magnification study's observers' pooled scatter about their fitted edges (results/uncertainty/edge_noise.tsv)."
  view_window_steps:
    type: integer
    minimum: 0
    description: "Warm start: the refit searches the default preoperative view +- this many views of geometry.rotation_increment_deg (the postoperative views stay within geometry.postop_view_window_deg of the preoperative one) [views]."
  magnification_window_steps:
    type: integer
    minimum: 0
    description: "Warm start: the refit scans the default preoperative magnification +- this many steps of geometry.magnification_step_pct [steps]."
  clavicle_window_steps:
    type: integer
    minimum: 0
    description: "Warm start: the refit scans the default clavicle ratio +- this many steps of geometry.clavicle_ratio_step (then refines as configured) [steps]."
  jitter_grid:
    type: boolean
    description: "Shift each draw's magnification grid by a uniform phase of +- half a step, so the grid's quantisation enters the spread of the draws."
  method_error:
    type: string
    enum: [none, virtual_surgery, sensitivity]
    description: "The method's own error added to each interval (docs/uncertainty.md): none = the annotation noise only; virtual_surgery = the RMS of the converged virtual surgeries' apparent displacement per component (results/verification/virtual_surgery.tsv, expected zero by construction); sensitivity = the spread of the sensitivity analyses method_error_analyses about each patient's default cell (results/sensitivity/<analysis>.tsv); never the demo's ground truth. Intervals: value +- k sqrt(SD_draws^2 + SD_method^2), k as coverage_factor."
  coverage_factor:
    type: string
    enum: [welch_satterthwaite, normal]
    description: "Coverage factor k of the reported interval value +- k sqrt(SD_draws^2 + SD_method^2) when a method-error term is used (docs/uncertainty.md): welch_satterthwaite = the Student t quantile at the Welch-Satterthwaite effective degrees of freedom nu_eff = u_c^4 / sum(u_i^4 / nu_i) (JCGM 100:2008, G.4), with draws_usable - 1 degrees of freedom for SD_draws and the method-error table's dof for SD_method; normal = the normal quantile z of uncertainty.level. With method_error: none the reported interval is the draws' percentile interval either way."
  method_error_analyses:
    type: array
    minItems: 1
    uniqueItems: true
    items: {type: string, enum: [rotation, magnification, ratio, sphere_area, nodes, resection]}
    description: "Sensitivity analyses whose spread is the method error with method_error: sensitivity: settings the method could equally have run with (the view grid, the mesh density), not deliberate perturbations of a fitted value or settings past the method's domain [-]."
required: [in_document, draws, seed, level, components, contour_noise_mm, edge_noise_mm, view_window_steps, magnification_window_steps,
           clavicle_window_steps, jitter_grid, method_error, coverage_factor, method_error_analyses]
