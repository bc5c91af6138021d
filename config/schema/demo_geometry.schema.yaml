$schema: "https://json-schema.org/draft/2020-12/schema"
title: demo.geometry
description: Calibration of the synthetic geometry cohort (thesis 4.2.1, 5.2; docs/geometry.md).
type: object
additionalProperties: false
required: [anatomy, projection, size_scale, tuberosity_gap_mm, spherical_cap, glenoid_gap_mm, neck_cut_depth_mm, cut_angle_deg, head_changes,
           ct_noise_hu, ct_cortical_hu, ct_cortical_mm, clavicle_depth_mm, click_spacing_shape,
           collimation_fraction, collimation_medial_mm, sid_mm, centring_sd_mm, centring_fixed_mm, n_patients, n_flagged, flag_indications, indication_counts, n_female_included,
           n_left_included, n_eccentric_included, surgeon_counts_included, n_operators,
           operator_noise_mm, edge_click_sd_mm, age_mean_years, age_sd_years, age_min_years, age_max_years, bmi_mean,
           bmi_sd, bmi_min, bmi_max, cor_medial_mean_mm, cor_medial_sd_mm, cor_inferior_mean_mm,
           cor_inferior_sd_mm, prolongation_mean_mm, prolongation_residual_sd_mm,
           prolongation_group_means_mm, lateral_mean_mm, lateral_sd_mm, head_radius_mm,
           neck_shaft_angle_deg, retroversion_deg, tuberosity_scale, shaft_radius_mm, shaft_taper,
           ct_length_mm, ct_pixel_mm, ct_slice_mm, ct_bone_hu, magnification_mean_pct,
           magnification_sd_pct, magnification_range_pct, postop_ratio_range, arm_rotation_deg,
           postop_rotation_change_deg, abduction_deg, trunk_rotation_deg, component_tilt_sd_deg,
           anchor_tilt_deg, resection_depth, rows, columns, pixel_spacing_mm, imager_pixel_spacing_mm,
           contour_points_humerus, contour_points_clavicle, only_shoulders]
properties:
  anatomy: {type: string, enum: [opensim, analytic], description: "Demo bones: opensim = the OpenSim model's humerus, scapula (glenoid) and clavicle from data.msk.model_dir, deformed per shoulder (docs/geometry.md); analytic = convex primitives (fast tests)."}
  projection: {type: string, enum: [orthographic, point_source], description: "Radiograph projection: orthographic = one magnification per film (the thesis's model); point_source = source-image distance, per-film centring, magnification by depth (needs anatomy opensim)."}
  size_scale: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 2, maxItems: 2, description: "opensim: range of the overall scale of the template humerus [-]."}
  tuberosity_gap_mm: {type: array, items: {type: number, minimum: 0}, minItems: 2, maxItems: 2, description: "opensim: range of the height of the head's apex above the greater tuberosity [mm]."}
  spherical_cap: {type: boolean, description: "opensim: the template's articular cap moved radially onto the sphere it was fitted with, so the true head centre is exact (false: the OpenSim head as it is, about 0.5 mm rms off its sphere)."}
  glenoid_gap_mm: {type: array, items: {type: number, exclusiveMinimum: 1.5}, minItems: 2, maxItems: 2, description: "opensim: range of the joint gap between the head and the glenoid on the CT [mm]."}
  neck_cut_depth_mm: {type: array, items: {type: number}, minItems: 2, maxItems: 2, description: "opensim: range of the level of the surgeon's cut: where it crosses the true neck axis, below the articular margin [mm]."}
  cut_angle_deg: {type: number, minimum: 0, maximum: 30, description: "opensim: the cut's normal is the true neck axis turned by up to this in inclination and in version, each uniform in +-this [deg]."}
  head_changes:
    type: object
    additionalProperties: false
    required: [cta, oa]
    description: "opensim: humeral-head changes of the indications (src/rtsa/demo/pathology.py, docs/geometry.md), drawn on a share of the shoulders of the listed indications."
    properties:
      cta:
        type: object
        additionalProperties: false
        required: [indications, share, femoralisation_deg, collapse_depth_mm, collapse_tilt_deg]
        description: "Cuff-tear arthropathy: femoralisation (the tuberosity rounded onto the head's sphere) and superior collapse (Hamada grade 5)."
        properties:
          indications: {type: array, items: {type: string}, description: "Sheet indications that may have it."}
          share: {type: number, minimum: 0, maximum: 1, description: "Share of those shoulders drawn with it [-]."}
          femoralisation_deg: {type: array, items: {type: number, minimum: 0, maximum: 90}, minItems: 2, maxItems: 2, description: "Range: bone outside the sphere within this of the superior pole moved onto it [deg]."}
          collapse_depth_mm: {type: array, items: {type: number, minimum: 0}, minItems: 2, maxItems: 2, description: "Range: the superior head flattened this far inside the sphere [mm]."}
          collapse_tilt_deg: {type: array, items: {type: number, minimum: 0, maximum: 90}, minItems: 2, maxItems: 2, description: "Range: the facet's normal, the superior pole tilted towards the neck axis [deg]."}
      oa:
        type: object
        additionalProperties: false
        required: [indications, share, osteophyte_mm, flattening_mm, flattening_tilt_deg]
        description: "Osteoarthritis: marginal osteophyte, largest inferiorly (Samilson-Prieto grades by its height), and a flattened articular surface."
        properties:
          indications: {type: array, items: {type: string}, description: "Sheet indications that may have it."}
          share: {type: number, minimum: 0, maximum: 1, description: "Share of those shoulders drawn with it [-]."}
          osteophyte_mm: {type: array, items: {type: number, minimum: 0}, minItems: 2, maxItems: 2, description: "Range: height of the inferior marginal osteophyte [mm]."}
          flattening_mm: {type: array, items: {type: number, minimum: 0}, minItems: 2, maxItems: 2, description: "Range: the articular surface flattened this far inside the sphere [mm]."}
          flattening_tilt_deg: {type: array, items: {type: number, minimum: 0, maximum: 90}, minItems: 2, maxItems: 2, description: "Range: the facet's normal, the neck axis tilted posteriorly [deg]."}
  ct_noise_hu: {type: number, minimum: 0, description: "SD of the CT noise [HU]."}
  ct_cortical_hu: {type: number, exclusiveMinimum: 0, description: "opensim: HU of the cortical shell [HU]."}
  ct_cortical_mm: {type: number, minimum: 0, description: "opensim: thickness of the cortical shell [mm]."}
  clavicle_depth_mm: {type: array, items: {type: number}, minItems: 2, maxItems: 2, description: "opensim: range of the depth of the clavicle's lateral half anterior of the head centre (towards the source of an AP film) [mm]."}
  click_spacing_shape: {type: number, exclusiveMinimum: 0, description: "opensim: gaps between an operator's clicks along an outline ~ Gamma(shape); smaller = more irregular [-]."}
  collimation_fraction: {type: number, minimum: 0, maximum: 1, description: "opensim: share of the films collimated on the medial side [-]."}
  collimation_medial_mm: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 2, maxItems: 2, description: "opensim: range of the collimation edge's distance medial of the joint, true size [mm]."}
  sid_mm: {type: array, items: {type: number, exclusiveMinimum: 200}, minItems: 2, maxItems: 2, description: "point_source: range of the source-image distance per film (DistanceSourceToDetector) [mm]."}
  centring_sd_mm: {type: number, minimum: 0, description: "point_source: SD of the joint's offset from the nominal central ray, per axis and film [mm]."}
  centring_fixed_mm:
    type: ["null", array]
    items: {type: array, items: {type: number}, minItems: 2, maxItems: 2}
    minItems: 2
    maxItems: 2
    description: "point_source: [[pre_x, pre_y], [post_x, post_y]] centring errors of the two films (image axes, joint plane) used instead of the drawn ones [mm]; null = drawn. The draw is still made, so every other draw of the shoulder stays the same (the centring sensitivity sets it)."
  n_patients: {type: integer, minimum: 8, description: "Patients (one of them operated on both sides, so n_patients + 1 shoulders)."}
  n_flagged: {type: integer, minimum: 0, description: "Patients flagged in the sheet for poor radiograph quality (excluded)."}
  flag_indications: {type: array, items: {type: string}, description: "Indications the flagged patients are drawn from."}
  indication_counts:
    type: object
    additionalProperties: {type: integer, minimum: 0}
    description: "Indication per patient, before the exclusions (must add up to n_patients)."
  n_female_included: {type: integer, minimum: 1, description: "Women among the included patients."}
  n_left_included: {type: integer, minimum: 1, description: "Left shoulders among the included shoulders."}
  n_eccentric_included: {type: integer, minimum: 1, description: "Included shoulders with the 4 mm eccentric glenosphere."}
  surgeon_counts_included:
    type: object
    additionalProperties: {type: integer, minimum: 0}
    description: "Included shoulders per surgeon (must add up to the included shoulders)."
  n_operators: {type: integer, minimum: 1, description: "Operators who segmented the radiographs."}
  operator_noise_mm:
    type: object
    additionalProperties: {type: number, minimum: 0}
    description: "SD of each operator's click normal to a traced bone outline, at true size [mm]."
  edge_click_sd_mm: {type: number, minimum: 0, description: "SD of an operator's click perpendicular to an implant edge, image mm [mm]; the magnification demo's observers use it too (one population of operators)."}
  age_mean_years: {type: number, description: "Mean age [years]."}
  age_sd_years: {type: number, exclusiveMinimum: 0, description: "SD of age [years]."}
  age_min_years: {type: number, description: "Youngest [years]."}
  age_max_years: {type: number, description: "Oldest [years]."}
  bmi_mean: {type: number, description: "Mean BMI [kg/m2]."}
  bmi_sd: {type: number, exclusiveMinimum: 0, description: "SD of BMI [kg/m2]."}
  bmi_min: {type: number, description: "Lowest BMI [kg/m2]."}
  bmi_max: {type: number, description: "Highest BMI [kg/m2]."}
  cor_medial_mean_mm: {type: number, description: "Mean medial COR shift [mm]."}
  cor_medial_sd_mm: {type: number, exclusiveMinimum: 0, description: "SD of the medial COR shift [mm]."}
  cor_inferior_mean_mm: {type: number, description: "Mean inferior COR shift [mm]."}
  cor_inferior_sd_mm: {type: number, exclusiveMinimum: 0, description: "SD of the inferior COR shift [mm]."}
  prolongation_mean_mm: {type: number, description: "Mean prolongation along the humeral axis before the group calibration [mm]."}
  prolongation_residual_sd_mm: {type: number, minimum: 0, description: "SD of the individual prolongation residual [mm]."}
  prolongation_group_means_mm:
    type: object
    additionalProperties: {type: number}
    description: "Group means of the axial prolongation of the included shoulders [mm], matched by least squares (sex, side, glenosphere, surgeon)."
  lateral_mean_mm: {type: number, description: "Mean lateral displacement of the humerus [mm]."}
  lateral_sd_mm: {type: number, exclusiveMinimum: 0, description: "SD of the lateral displacement [mm]."}
  head_radius_mm: {type: array, items: {type: number}, minItems: 2, maxItems: 2, description: "Range of the head radius [mm]."}
  neck_shaft_angle_deg: {type: array, items: {type: number}, minItems: 2, maxItems: 2, description: "Range of the neck-shaft angle [deg]."}
  retroversion_deg: {type: array, items: {type: number}, minItems: 2, maxItems: 2, description: "Range of the retroversion [deg]."}
  tuberosity_scale: {type: array, items: {type: number}, minItems: 2, maxItems: 2, description: "Range of the greater tuberosity's size factor [-]."}
  shaft_radius_mm: {type: array, items: {type: number}, minItems: 2, maxItems: 2, description: "Range of the proximal shaft radius [mm]."}
  shaft_taper: {type: array, items: {type: number}, minItems: 2, maxItems: 2, description: "Range of the relative taper of the shaft radius over the CT length [-]."}
  ct_length_mm: {type: number, exclusiveMinimum: 40, description: "Length of humerus in the CT, from the top of the head [mm]."}
  ct_pixel_mm: {type: number, exclusiveMinimum: 0, description: "Demo CT pixel spacing [mm] (thesis scanner 0.39)."}
  ct_slice_mm: {type: number, exclusiveMinimum: 0, description: "Demo CT slice spacing [mm] (thesis 1.5)."}
  ct_bone_hu: {type: number, exclusiveMinimum: 0, description: "HU inside bone (soft tissue 0) [HU]."}
  magnification_mean_pct: {type: number, description: "Mean radiographic magnification [%]."}
  magnification_sd_pct: {type: number, exclusiveMinimum: 0, description: "SD of magnification [%]."}
  magnification_range_pct: {type: array, items: {type: number}, minItems: 2, maxItems: 2, description: "Truncation of the drawn magnifications [%]."}
  postop_ratio_range: {type: array, items: {type: number}, minItems: 2, maxItems: 2, description: "Range of (1 + M_post) / (1 + M_pre) [-]."}
  arm_rotation_deg: {type: array, items: {type: number}, minItems: 2, maxItems: 2, description: "Arm rotation about the humeral axis on the preoperative radiograph, relative to the CT [deg]."}
  postop_rotation_change_deg: {type: number, minimum: 0, description: "Largest change of the arm rotation on the postoperative radiograph [deg]."}
  abduction_deg: {type: array, items: {type: number}, minItems: 2, maxItems: 2, description: "In-plane rotation of the humerus (abduction) [deg]."}
  trunk_rotation_deg: {type: number, minimum: 0, description: "Largest in-plane rotation of the postoperative radiograph relative to the preoperative one [deg]."}
  component_tilt_sd_deg: {type: number, minimum: 0, description: "SD of the humeral component's tilt from the humeral axis [deg]."}
  anchor_tilt_deg: {type: number, minimum: 0, description: "Largest tilt of the glenosphere anchor from horizontal [deg]."}
  resection_depth: {type: array, items: {type: number}, minItems: 2, maxItems: 2, description: "Range of the resection plane's distance from the head centre along the neck axis, in head radii [-]."}
  rows: {type: integer, minimum: 256, description: "Radiograph rows [pixels]."}
  columns: {type: integer, minimum: 256, description: "Radiograph columns [pixels]."}
  pixel_spacing_mm: {type: number, exclusiveMinimum: 0, description: "Radiograph PixelSpacing [mm] (device 0.136, demo 2x2 binned)."}
  imager_pixel_spacing_mm: {type: number, exclusiveMinimum: 0, description: "Radiograph ImagerPixelSpacing [mm]."}
  contour_points_humerus: {type: integer, minimum: 8, description: "Points an operator clicks along the humerus [-]."}
  contour_points_clavicle: {type: integer, minimum: 8, description: "Points an operator clicks along the clavicle [-]."}
  only_shoulders: {type: array, items: {type: string}, description: "Write only these shoulders (small test cohorts); empty = all."}
