$schema: "https://json-schema.org/draft/2020-12/schema"
title: geometry
description: Settings of the per-shoulder geometry method (thesis 4.2.3-4.2.10; docs/geometry.md).
type: object
additionalProperties: false
required: [bone_threshold_hu, mesh_nodes, head_band_mm, sphere_method, sphere_keep_fraction, sphere_trim_k,
           sphere_trim_floor_mm, sphere_normal_max_deg, sphere_max_iterations, segmentation_unit,
           stl_orientation, surface_level, resection_rule, cut_level_range, cut_level_step, cut_angle_range_deg, cut_neck_shaft_angle_deg, resection_offset_mm, distal_band_mm, rotation_increment_deg,
           magnification_range_pct, magnification_step_pct, fixed_magnification_pct,
           clavicle_ratio_range, clavicle_ratio_step, clavicle_refine_step, fixed_clavicle_ratio,
           postop_magnification, postop_model, articular_tolerance_mm, model_resection_depth,
           postop_view_window_deg, view_selection, contour_outline, search, keep_views, eccentric_offset_mm,
           min_axis_angle_deg, min_iou_humerus, min_iou_clavicle, min_contour_points, parallax]
properties:
  bone_threshold_hu: {type: number, description: "Bone threshold of the CT segmentation [HU]."}
  mesh_nodes: {type: integer, minimum: 100, description: "Node count after quadric edge collapse decimation [-] (thesis 10000)."}
  head_band_mm: {type: number, exclusiveMinimum: 0, description: "Sphere-fit points lie within this vertical distance of the top of the head [mm]."}
  sphere_method:
    type: string
    enum: [trimmed, band]
    description: "Articular sphere: fitted to every node of the head band (band, thesis) or to the band's articular nodes, outliers trimmed (trimmed; rtsa.geometry.sphere, docs/geometry.md)."
  sphere_keep_fraction: {type: number, exclusiveMinimum: 0, maximum: 1, description: "Trimmed, stage 1: least trimmed squares over this fraction of the band nodes [-]."}
  sphere_trim_k: {type: number, exclusiveMinimum: 0, description: "Trimmed, stage 2: band nodes beyond this many robust SDs (1.4826 x MAD) of the inliers' residuals are outliers [-]."}
  sphere_trim_floor_mm: {type: number, minimum: 0, description: "Trimmed: residuals below this are never outliers [mm]."}
  sphere_normal_max_deg: {type: ["number", "null"], exclusiveMinimum: 0, maximum: 180, description: "Trimmed and the margin cut: a node's surface normal must lie within this of the radial direction [deg]; null = normals not used."}
  sphere_max_iterations: {type: integer, minimum: 1, description: "Trimmed: at most this many refits per stage [-]."}
  segmentation_unit:
    type: string
    enum: [px, mm]
    description: "Unit of the segmentation CSVs' X and Y: pixels, or mm as Fiji reports a calibrated DICOM (converted with its PixelSpacing); the sheet's optional segmentation_unit column overrides it per shoulder."
  stl_orientation:
    type: string
    enum: [rotate, refuse]
    description: "An STL given in the sheet's ct column whose longest extent is not along z, or whose head is at the bottom: rotated into place with a log line (rotate) or an input error (refuse)."
  resection_rule:
    type: string
    enum: [fitted, margin, articular]
    description: "Resected model of the postoperative fit: a plane cut whose level and inclination the postoperative fit finds (fitted; rtsa.geometry.cut), a plane cut at the articular margin normal to the neck axis (margin) or the nodes near the sphere removed (articular, thesis; with model_resection_depth a neck cut)."
  cut_level_range: {type: array, items: {type: number}, minItems: 2, maxItems: 2, description: "Fitted rule: the cut levels searched, head radii below the head centre (negative: above it) [-]."}
  cut_level_step: {type: number, exclusiveMinimum: 0, description: "Fitted rule: step of the level scan [head radii]."}
  cut_angle_range_deg: {type: array, items: {type: number}, minItems: 2, maxItems: 2, description: "Fitted rule: the cut normal turned from the estimated neck axis within this, in the plane of the neck and humeral axes [deg]."}
  cut_neck_shaft_angle_deg: {type: ["number", "null"], exclusiveMinimum: 90, exclusiveMaximum: 180, description: "Fitted rule: the family of cuts oriented at this angle from the distal humeral axis, towards the articular surface [deg]; null = the normal of the articular margin's rim."}
  surface_level:
    type: string
    enum: [threshold, half_maximum]
    description: "Where the CT surface lies between bone and soft tissue: at bone_threshold_hu (threshold, thesis) or half way from the soft tissue to the local cortical maximum (half_maximum; rtsa.geometry.mesh)."
  resection_offset_mm: {type: number, description: "Margin rule: the cut plane this far beyond the articular margin towards the shaft [mm]; negative = towards the head."}
  distal_band_mm: {type: array, items: {type: number}, minItems: 2, maxItems: 2, description: "Distance band from the distal end whose mean is the second axis point [mm]."}
  rotation_increment_deg: {type: number, exclusiveMinimum: 0, description: "Rotation increment of the model about its axis [deg] (5 = 72 views)."}
  magnification_range_pct:
    type: array
    items: {type: number}
    maxItems: 2
    description: "Magnification scan range [%]; empty = the observed min and max of results/magnification/statistics.tsv."
  magnification_step_pct: {type: number, exclusiveMinimum: 0, description: "Step of the magnification scan [%]."}
  fixed_magnification_pct: {type: ["number", "null"], description: "Fixed magnification instead of the scan [%] (sensitivity analysis)."}
  clavicle_ratio_range: {type: array, items: {type: number}, minItems: 2, maxItems: 2, description: "Mutual magnification scan of the clavicle fit [-] (thesis 90-110 %)."}
  clavicle_ratio_step: {type: number, exclusiveMinimum: 0, description: "Step of the clavicle scan [-] (thesis 1 %)."}
  clavicle_refine_step: {type: ["number", "null"], description: "Finer step around the best clavicle ratio [-]; null = no refinement."}
  fixed_clavicle_ratio: {type: ["number", "null"], description: "Fixed postop-to-preop image scale instead of the clavicle scan [-]."}
  postop_magnification:
    type: string
    enum: [clavicle, scan]
    description: "Postoperative humerus scale from the preoperative magnification and the clavicle ratio (clavicle) or scanned independently (scan)."
  postop_model:
    type: string
    enum: [resected, full]
    description: "Postoperative contour fitted to the model with its head resected (resected; resection_rule) or to the whole model (full)."
  articular_tolerance_mm: {type: number, minimum: 0, description: "Model nodes this close to the fitted sphere are articular surface [mm]."}
  model_resection_depth: {type: ["number", "null"], description: "Resected model also cut perpendicular to the estimated neck axis this many head radii below the centre [-]; null = articular surface only."}
  postop_view_window_deg: {type: ["number", "null"], description: "Postoperative views searched within this angle of the preoperative view [deg]; null = full circle."}
  view_selection:
    type: string
    enum: [joint, preop]
    description: "How the two humerus views are chosen: joint (of the thesis's pair and the pair around the postoperative contour's own best view, the larger preop + postop IoU sum) or preop (thesis: the best preoperative view, the postoperative within postop_view_window_deg of it)."
  contour_outline:
    type: string
    enum: [hull, segmented]
    description: "Humerus contour fitted as its convex hull (hull) or as clicked (segmented)."
  search:
    type: string
    enum: [pruned, exhaustive]
    description: "Search over views and magnifications (docs/geometry.md)."
  keep_views: {type: integer, minimum: 1, description: "Views kept after the coarse pass of the pruned search [-]."}
  eccentric_offset_mm: {type: number, minimum: 0, description: "Inferior offset of the eccentric glenosphere [mm]."}
  min_axis_angle_deg: {type: number, exclusiveMinimum: 0, description: "Smallest angle between the implant axes [deg]; below it the edges are an input error."}
  min_iou_humerus: {type: number, minimum: 0, maximum: 1, description: "Humerus fits below this IoU do not converge [-]."}
  min_iou_clavicle: {type: number, minimum: 0, maximum: 1, description: "Clavicle fits below this IoU do not converge [-]."}
  min_contour_points: {type: integer, minimum: 3, description: "Fewest points of a contour [-]."}
  parallax:
    type: object
    additionalProperties: false
    required: [correct, clavicle_depth_mm]
    description: "Beyond the thesis: parallax between the clavicle plane and the joint plane of point-source films (rtsa.geometry.parallax, docs/geometry.md)."
    properties:
      correct: {type: boolean, description: "false: the thesis's method; true: both films' clavicle contours scaled about the detector centre by (SOD - d)/SOD, SOD = DistanceSourceToDetector / (1 + M/100) with the fitted M, then the method refitted once. A film without DistanceSourceToDetector (0018,1110) is an input error."}
      clavicle_depth_mm: {type: number, minimum: 0, maximum: 200, description: "Population depth d of the traced clavicle anterior of the glenohumeral joint (towards the source of an AP film) [mm]."}
