$schema: "https://json-schema.org/draft/2020-12/schema"
title: geometry
description: Settings of the per-shoulder geometry method (thesis 4.2.3-4.2.10; docs/geometry.md).
type: object
additionalProperties: false
required: [bone_threshold_hu, mesh_nodes, head_band_mm, distal_band_mm, rotation_increment_deg,
           magnification_range_pct, magnification_step_pct, fixed_magnification_pct,
           clavicle_ratio_range, clavicle_ratio_step, clavicle_refine_step, fixed_clavicle_ratio,
           postop_magnification, postop_model, articular_tolerance_mm, model_resection_depth,
           postop_view_window_deg, contour_outline, search, keep_views, eccentric_offset_mm,
           min_axis_angle_deg, min_iou_humerus, min_iou_clavicle, min_contour_points]
properties:
  bone_threshold_hu: {type: number, description: "Bone threshold of the CT segmentation [HU]."}
  mesh_nodes: {type: integer, minimum: 100, description: "Node count after quadric edge collapse decimation [-] (thesis 10000)."}
  head_band_mm: {type: number, exclusiveMinimum: 0, description: "Sphere-fit points lie within this vertical distance of the top of the head [mm]."}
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
    description: "Postoperative contour fitted to the model without its articular surface (resected) or to the whole model (full)."
  articular_tolerance_mm: {type: number, minimum: 0, description: "Model nodes this close to the fitted sphere are articular surface [mm]."}
  model_resection_depth: {type: ["number", "null"], description: "Resected model also cut perpendicular to the estimated neck axis this many head radii below the centre [-]; null = articular surface only."}
  postop_view_window_deg: {type: ["number", "null"], description: "Postoperative views searched within this angle of the preoperative view [deg]; null = full circle."}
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
