$schema: "https://json-schema.org/draft/2020-12/schema"
title: RTSA dissertation workflow configuration
description: >
  Top level of config/config.yaml. The sections of later stages (geometry, cohort, msk,
  surgery, report, ...) are validated by their own schema, config/schema/<section>.schema.yaml.
  The schemas set no defaults: config/config.yaml holds every value, and every key is required
  (a config given with --configfile is merged over config/config.yaml).
type: object
additionalProperties: false
required: [data, demo, magnification, plausibility, figures, geometry, cohort, verification, sensitivity, msk,
           surgery, report, uncertainty, patients, study]
properties:
  data:
    type: object
    additionalProperties: false
    description: Raw data of a real study. Empty paths select the generated demo cohort.
    required: [magnification, msk, geometry]
    properties:
      magnification:
        type: object
        additionalProperties: false
        required: [sheet, images_dir, annotations_dir]
        properties:
          demo: {type: boolean, description: "(optional, default false) In a study folder (study.yaml) with no sheet: true runs the stage on the generated demo, false leaves it out of the run and the document. Outside a study an empty sheet always selects the demo."}
          sheet:
            type: string
            description: Path of radiographs.tsv (image_id, patient_id, sex, age, height_cm, weight_kg, file, exclude, exclusion_reason); empty = demo.
          images_dir:
            type: string
            description: Folder the sheet's file column is relative to; empty = the sheet's folder.
          annotations_dir:
            type: string
            description: Folder of annotation CSVs <image_id>/<observer>.csv (pixels); empty = <sheet folder>/annotations.
    patternProperties:
      "^(geometry|msk)$": {type: object}
  demo:
    type: object
    additionalProperties: false
    description: Synthetic demo cohort, generated deterministically from the seed.
    required: [seed, magnification, geometry]
    properties:
      seed:
        type: integer
        description: Seed of every random draw of the demo generator.
      magnification:
        type: object
        additionalProperties: false
        description: Calibration of the magnification study (thesis 4.1 and 5.1).
        required: [n_images, n_rotation_flagged, n_missing_spacing, female_fraction, age_mean_years,
                   age_sd_years, age_min_years, age_max_years, magnification_mean_pct,
                   magnification_sd_pct, magnification_min_pct, magnification_max_pct, male_excess_pct,
                   bmi_slope_pct_per_kg_m2, n_independent_images, n_independent_observers,
                   rows, columns, pixel_spacing_mm,
                   imager_pixel_spacing_mm, only_images, films, implant]
        properties:
          n_images: {type: integer, minimum: 6, description: "Radiographs (one per patient)."}
          n_rotation_flagged: {type: integer, minimum: 0, description: "Images flagged in the sheet for obvious arm rotation."}
          n_missing_spacing: {type: integer, minimum: 0, description: "DICOM files written without pixel-spacing tags."}
          female_fraction: {type: number, minimum: 0, maximum: 1, description: "Fraction of women among the included patients."}
          age_mean_years: {type: number, description: "Mean age at surgery [years]."}
          age_sd_years: {type: number, exclusiveMinimum: 0, description: "SD of age [years]."}
          age_min_years: {type: number, description: "Youngest patient [years]."}
          age_max_years: {type: number, description: "Oldest patient [years]."}
          magnification_mean_pct: {type: number, description: "Mean magnification of the included images [%]."}
          magnification_sd_pct: {type: number, exclusiveMinimum: 0, description: "SD of magnification [%]."}
          magnification_min_pct: {type: number, description: "Lower truncation of the drawn magnification of included images [%]."}
          magnification_max_pct: {type: number, description: "Upper truncation of the drawn magnification of included images [%]."}
          male_excess_pct: {type: number, description: "Magnification excess of men beyond the weight effect [%]."}
          bmi_slope_pct_per_kg_m2: {type: number, description: "Rise of magnification with the body mass index [% per kg/m2]."}
          n_independent_images: {type: integer, minimum: 2, description: "Images read by every independent observer."}
          n_independent_observers: {type: integer, minimum: 2, description: "Independent observers."}
          rows: {type: integer, minimum: 512, description: "Film rows [pixels] (device 2667)."}
          columns: {type: integer, minimum: 512, description: "Film columns [pixels] (device 1945)."}
          pixel_spacing_mm: {type: number, exclusiveMinimum: 0, description: "PixelSpacing written [mm]."}
          imager_pixel_spacing_mm: {type: number, exclusiveMinimum: 0, description: "ImagerPixelSpacing written [mm]."}
          only_images: {type: array, items: {type: string}, description: "Write only these image ids (the whole study's cohort, conditions and clicks); empty = all."}
          films:
            type: object
            additionalProperties: false
            description: The films' imaging conditions (rtsa.demo.shoulder_film; docs/magnification.md, "Demo films").
            required: [monochrome1_fraction, dose_quanta, enhancement_gain, field, encodings, unreadable, focal_spot_mm, sid_mm]
            properties:
              monochrome1_fraction: {type: number, minimum: 0, maximum: 1, description: "Share of the films written MONOCHROME1."}
              dose_quanta: {type: array, minItems: 1, items: {type: number, exclusiveMinimum: 0}, description: "Dose levels: quanta per pixel behind the arm's soft tissue beside the body, in equal shares."}
              enhancement_gain:
                type: object
                description: "Edge-enhancement levels: the range [min, max] of the unsharp-mask gain of each."
                required: [none, moderate, strong]
                additionalProperties: false
                patternProperties:
                  "^(none|moderate|strong)$": {type: array, minItems: 2, maxItems: 2, items: {type: number, minimum: 0}}
              field:
                type: object
                description: "Shares of the fields of view: the whole detector, collimated, collimated and written as its field only."
                required: [full, collimated, cropped]
                additionalProperties: false
                patternProperties:
                  "^(full|collimated|cropped)$": {type: number, minimum: 0}
              encodings:
                type: object
                description: "Shares of the transfer syntaxes: explicit (Explicit VR Little Endian), rle (RLE Lossless), jpeg_ls (JPEG-LS Lossless), jpeg_lossless (JPEG Lossless, process 14 SV1)."
                additionalProperties: false
                minProperties: 1
                patternProperties:
                  "^(explicit|rle|jpeg_ls|jpeg_lossless)$": {type: number, minimum: 0}
              unreadable:
                type: object
                description: "Films unreadable on purpose, by kind."
                required: [off_film, motion_blur, dense_bone]
                additionalProperties: false
                patternProperties:
                  "^(off_film|motion_blur|dense_bone)$": {type: integer, minimum: 0}
              focal_spot_mm: {type: array, minItems: 2, maxItems: 2, items: {type: number, exclusiveMinimum: 0}, description: "Range of the focal spot size (FWHM) [mm]."}
              sid_mm: {type: array, minItems: 2, maxItems: 2, items: {type: number, exclusiveMinimum: 0}, description: "Range of the source-image distance [mm] (ground truth only)."}
          implant:
            type: object
            additionalProperties: false
            description: The SMR Reverse implant's parts on the films (rtsa.demo.reverse_implant), true size.
            required: [body_height_mm, glenosphere_diameters_mm, polyethylene_glenosphere_mm, stem_diameter_mm,
                       stem_tip_diameter_mm, stem_length_mm, screws, screw_length_mm]
            properties:
              body_height_mm: {type: array, minItems: 2, maxItems: 2, items: {type: number, exclusiveMinimum: 0}, description: "Range of the humeral body's height [mm]."}
              glenosphere_diameters_mm: {type: array, minItems: 1, items: {type: number, exclusiveMinimum: 0}, description: "Glenosphere sizes [mm]."}
              polyethylene_glenosphere_mm: {type: array, items: {type: number, exclusiveMinimum: 0}, description: "Glenosphere sizes made of polyethylene [mm]."}
              stem_diameter_mm: {type: array, minItems: 2, maxItems: 2, items: {type: number, exclusiveMinimum: 0}, description: "Range of the stem diameter below the taper [mm]."}
              stem_tip_diameter_mm: {type: array, minItems: 2, maxItems: 2, items: {type: number, exclusiveMinimum: 0}, description: "Range of the stem diameter at its tip [mm]."}
              stem_length_mm: {type: array, minItems: 2, maxItems: 2, items: {type: number, exclusiveMinimum: 0}, description: "Range of the stem length [mm]."}
              screws: {type: array, minItems: 2, maxItems: 2, items: {type: integer, minimum: 0}, description: "Fewest and most baseplate screws."}
              screw_length_mm: {type: array, minItems: 2, maxItems: 2, items: {type: number, exclusiveMinimum: 0}, description: "Range of the screw length [mm]."}
    patternProperties:
      "^(geometry|msk)$": {type: object}
  magnification:
    type: object
    additionalProperties: false
    description: Radiographic magnification study (thesis 4.1).
    required: [true_diameter_mm, spacing_tag, spacing_fallback, device_correction, main_observer,
               icc_include_main_observer, min_points_per_edge, max_edge_angle_deg, alpha, effect_size_min_df, readings,
               auto_observer, autoread]
    properties:
      true_diameter_mm: {type: number, exclusiveMinimum: 0, description: "True diameter of the humeral body [mm]."}
      spacing_tag:
        type: string
        enum: [PixelSpacing, ImagerPixelSpacing]
        description: DICOM spacing tag that converts pixels to mm (see docs/magnification.md).
      spacing_fallback: {type: boolean, description: "Convert the other spacing tag when the chosen one is absent."}
      device_correction: {type: number, exclusiveMinimum: 0, description: "ImagerPixelSpacing / PixelSpacing of the device, used when a file has no EstimatedRadiographicMagnificationFactor [-]."}
      main_observer: {type: string, description: "Observer who read every image."}
      icc_include_main_observer: {type: boolean, description: "Whether the main observer joins the independent observers in the ICC."}
      min_points_per_edge: {type: integer, minimum: 2, description: "Fewest points that define an edge line."}
      max_edge_angle_deg: {type: number, exclusiveMinimum: 0, description: "Largest angle between the two edge lines of a reading [deg]; above it the reading is excluded."}
      alpha: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, description: "Significance level."}
      effect_size_min_df: {type: number, minimum: 0, description: "Below this df the Welch t-test's Cohen's d carries a caution in its sentence [-]."}
      readings:
        type: string
        enum: [manual, auto, auto_where_missing]
        description: "Reading of each image in the cohort: the main observer's (manual, the thesis), the detector's (auto), or the main observer's and the detector's where the main one is missing or excluded (auto_where_missing)."
      auto_observer: {type: string, description: "Observer name of the automatic reading in per_image.tsv (must differ from the manual observers)."}
      autoread:
        type: object
        additionalProperties: false
        description: Automatic reading of the implant's edges (rtsa.magnification.autoread, docs/magnification.md).
        required: [magnification_range_pct, body_height_mm, search_width_px, search_angle_step_deg, candidates,
                   profile_step_mm, smoothing_px, ransac_residual_px, ransac_trials, min_edge_length_mm,
                   max_edge_gap_mm, max_edge_sagitta_px, max_rms_px, max_edge_blur_mm, min_contrast, min_confidence,
                   enabled]
        properties:
          magnification_range_pct: {type: array, items: {type: number}, minItems: 2, maxItems: 2, description: "Magnifications [%] the width of a candidate edge pair may correspond to."}
          body_height_mm: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 2, maxItems: 2, description: "Lowest and highest humeral body [mm]: the search's band is 0.8 x the lowest; a straight stretch longer than the highest (+5 mm, magnified) is not the body."}
          search_width_px: {type: integer, minimum: 4, description: "Width of the narrowest body on the reduced film of the search [pixels]; sets the reduction."}
          search_angle_step_deg: {type: number, exclusiveMinimum: 0, maximum: 30, description: "Step of the search's orientations [deg]."}
          candidates: {type: integer, minimum: 1, description: "Bands of the search measured at full resolution, best first."}
          profile_step_mm: {type: number, exclusiveMinimum: 0, description: "Spacing of the edge profiles along the edges [mm]."}
          smoothing_px: {type: number, exclusiveMinimum: 0, description: "SD of the Gaussian smoothing of each profile [pixels]."}
          ransac_residual_px: {type: number, exclusiveMinimum: 0, description: "Inlier distance of the parallel-pair RANSAC [pixels]."}
          ransac_trials: {type: integer, minimum: 1, description: "Random samples of the RANSAC."}
          min_edge_length_mm: {type: number, exclusiveMinimum: 0, description: "Shortest straight stretch of each edge [mm]."}
          max_rms_px: {type: number, exclusiveMinimum: 0, description: "Largest RMS distance of the inliers from their line [pixels]."}
          max_edge_gap_mm: {type: number, exclusiveMinimum: 0, description: "An edge's straight stretch ends at a gap between its points longer than this [mm]."}
          max_edge_sagitta_px: {type: number, exclusiveMinimum: 0, description: "Largest bow of a parabola through an edge's points over its stretch [pixels]."}
          max_edge_blur_mm: {type: number, exclusiveMinimum: 0, description: "Largest blur (SD) of the edge-profile model [mm]; above it the image is refused."}
          min_contrast: {type: number, minimum: 0, description: "Smallest step of each edge in pixel-noise SDs [-]."}
          min_confidence: {type: number, minimum: 0, maximum: 1, description: "Smallest confidence of a reading; below it the image is refused [-]."}
          enabled: {type: boolean, description: "Run the automatic edge reader. false: no automatic readings (magnification.readings must be manual); its agreement table says 'not computable' and Fig. 108 says so."}
  figures:
    type: object
    additionalProperties: false
    description: Figure style shared by every figure.
    required: [preset, presets, aspect, dpi, formats, palette]
    properties:
      preset: {type: string, description: "Name of the preset in presets that sets width and font size."}
      presets:
        type: object
        additionalProperties:
          type: object
          additionalProperties: false
          required: [width_mm, font_size_pt]
          properties:
            width_mm: {type: number, exclusiveMinimum: 0, description: "Figure width [mm]."}
            font_size_pt: {type: number, exclusiveMinimum: 0, description: "Base font size [pt]."}
      aspect: {type: number, exclusiveMinimum: 0, description: "Height / width of a figure [-]."}
      dpi: {type: integer, minimum: 72, description: "Resolution of raster formats [dots per inch]."}
      formats:
        type: array
        minItems: 1
        items: {type: string, enum: [pdf, png, svg]}
        contains: {const: png}
        uniqueItems: true
        description: File formats written for each figure (png is required; the report embeds it).
      palette:
        type: array
        minItems: 2
        items: {type: string, pattern: "^#[0-9a-fA-F]{6}$"}
        description: Colour cycle of the figures' lines and groups (hex RGB).
patternProperties:
  "^(plausibility|geometry|cohort|verification|sensitivity|msk|surgery|report|uncertainty|patients|study)$":
    type: object
    description: Section of a later stage, validated by config/schema/<section>.schema.yaml.
