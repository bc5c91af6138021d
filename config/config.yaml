# Configuration of the RTSA dissertation workflow: the single source of every setting.
# Every key the workflow reads is here with its value; the rules pass the values to the rtsa
# library, whose entry points and settings classes keep no defaults of their own.
# config/schema/*.schema.yaml describe each key (unit, range, allowed values) and require it: a
# missing, misspelt or mistyped key stops the run at start with a message naming it (the schemas
# set no defaults). A config passed with `--configfile` is merged over this file, so
# it only needs the keys it changes. With `data` left empty the workflow generates the synthetic
# demo cohort (results/demo/) and runs on it; point `data` at real files to run the same rules on them.
# The order of the keys in a section is part of the rules' parameters (Snakemake compares them
# as written): reordering a section makes its jobs run again, with the same results.

data:                            # raw data; empty paths select the generated demo
  magnification:                 # stage 1 (thesis 4.1)
    sheet: ""            # radiographs.tsv of a real study; empty = generated demo
    images_dir: ""       # folder the sheet's `file` column is relative to (empty = the sheet's folder)
    annotations_dir: ""  # folder with <image_id>/<observer>.csv (empty = <sheet folder>/annotations)
    demo: false          # a study folder (study.yaml) without a sheet: true runs this stage on the generated demo; false = absent (outside a study an empty sheet always selects the demo)
  msk:                   # OpenSim model and trials (third-party, CC BY 4.0: data/thoracoscapular/README.md)
    model_dir: data/thoracoscapular          # relative to the working directory; empty = no msk and surgery stages
    model_file: TSM_subject_noWeight.osim    # inside model_dir
    trial_pattern: "kinematics/{trial}_IK.mot"   # inside model_dir
  geometry:                      # stage 2 (thesis 4.2)
    sheet: ""            # shoulders.tsv of a real study; empty = generated demo (docs/geometry.md)
    root: ""             # folder the sheet's file columns are relative to (empty = the sheet's folder)
    demo: false          # a study folder without a sheet: true runs this stage (and verification, cohort, uncertainty) on the demo; false = absent

demo:                            # synthetic demo cohort (used while `data` is empty)
  seed: 20191204                 # seed of every random draw of the demo generator
  magnification:                 # magnification study (thesis 4.1, 5.1)
    n_images: 98                 # radiographs, one per patient (thesis 4.1)
    n_rotation_flagged: 3        # flagged in the sheet for obvious arm rotation
    n_missing_spacing: 1         # DICOM written without pixel-spacing tags
    female_fraction: 0.6596      # 62 of 94 included patients
    age_mean_years: 69.4         # age of the included patients: mean [years]
    age_sd_years: 8.7            # ... SD [years]
    age_min_years: 38            # ... youngest [years]
    age_max_years: 85            # ... oldest [years]
    magnification_mean_pct: 11.91 # magnification of the included images: mean [%] (thesis 5.1)
    magnification_sd_pct: 3.24   # ... SD [%]
    magnification_min_pct: 4.0      # truncation of the drawn distribution (published range 5.74-20.31)
    magnification_max_pct: 22.0  # ... upper truncation [%]
    male_excess_pct: 1.5         # sex effect beyond what the heavier weight of men explains
    bmi_slope_pct_per_kg_m2: 0.2    # rise of magnification with body thickness (BMI)
    n_independent_images: 20     # images read by every independent observer
    n_independent_observers: 5   # independent observers (ICC)
    rows: 2667                   # film size [pixels]: the device's whole detector (2667 x 1945 at ImagerPixelSpacing 0.143 mm)
    columns: 1945                # [pixels]
    pixel_spacing_mm: 0.136      # PixelSpacing written to the DICOM files [mm]
    imager_pixel_spacing_mm: 0.143 # ImagerPixelSpacing written [mm]
    only_images: []              # write only these image ids, with the whole study's cohort, conditions and clicks (fast tests); [] = all
    films:                       # the films' imaging conditions, each level in equal shares or the given ones (docs/magnification.md, "Demo films")
      monochrome1_fraction: 0.3  # share of the films written MONOCHROME1 (minimum = white) [-]
      dose_quanta: [60, 150, 400, 1500]  # dose levels: quanta per pixel behind the arm's soft tissue beside the body [-]
      enhancement_gain: {none: [0.0, 0.0], moderate: [0.6, 1.0], strong: [1.5, 2.5]}  # edge enhancement levels: range of the unsharp-mask gain (SD 1-3 mm) [-]
      field: {full: 0.5, collimated: 0.3, cropped: 0.2}  # field of view: the whole detector | collimated around the shoulder | collimated and written as its field only (shares)
      encodings: {explicit: 0.15, rle: 0.15, jpeg_ls: 0.4, jpeg_lossless: 0.3}  # transfer syntaxes (shares): Explicit VR Little Endian, RLE Lossless, JPEG-LS Lossless, JPEG Lossless SV1
      unreadable: {off_film: 1, motion_blur: 1, dense_bone: 1}  # films unreadable on purpose (among the included images the independent observers do not read)
      focal_spot_mm: [0.6, 1.2]  # focal spot size (FWHM) [mm]
      sid_mm: [1000.0, 1150.0]   # source-image distance (the ground truth's; the magnification is drawn with the cohort) [mm]
    implant:                     # the SMR Reverse implant's parts on the films (true size; docs/magnification.md, "Demo films", on the sources)
      body_height_mm: [30.0, 38.0]          # humeral body height, drawn per film [mm] (diameter: magnification.true_diameter_mm)
      glenosphere_diameters_mm: [36, 40, 44] # glenosphere sizes, one drawn per film [mm]
      polyethylene_glenosphere_mm: [44]     # sizes made of polyethylene (with a CoCrMo liner); the others CoCrMo (with a polyethylene liner) [mm]
      stem_diameter_mm: [10.0, 14.0]        # stem diameter below the taper [mm]
      stem_tip_diameter_mm: [6.0, 9.0]      # stem diameter at its tip [mm]
      stem_length_mm: [70.0, 120.0]         # stem length below the taper [mm]
      screws: [2, 4]                        # baseplate screws, fewest and most [-]
      screw_length_mm: [24.0, 40.0]         # screw length [mm]
  geometry:                      # geometry cohort (thesis 4.2.1, 5.2); see config/schema/demo_geometry.schema.yaml
    anatomy: opensim             # opensim: bones from data.msk.model_dir's humerus/scapula/clavicle.vtp | analytic: primitives (fast tests)
    projection: orthographic     # orthographic: one magnification per film (the thesis's model) | point_source (opensim only)
    n_patients: 34               # one of them operated on both sides: 35 shoulders
    n_flagged: 3                 # poor radiograph quality -> 31 patients, 32 shoulders
    indication_counts: {CTA: 20, OA: 7, PTD: 3, RA: 2, OCD: 1, PA: 1}   # per patient, before exclusions
    n_female_included: 20        # women among the included patients
    n_left_included: 11          # left shoulders among the included shoulders
    n_eccentric_included: 6      # small group (thesis Welch df 7.3)
    surgeon_counts_included: {S1: 10, S2: 8, S3: 7, S4: 5, S5: 1, S6: 1}   # S5, S6 operate rarely
    prolongation_group_means_mm: {F: 16.44, M: 12.02, L: 16.73, R: 14.01, eccentric: 17.97, concentric: 14.42,
                                  S1: 12.0, S2: 15.0, S3: 18.5, S4: 14.0}   # axial prolongation group means of the included shoulders [mm] (thesis 5.2)
    ct_pixel_mm: 0.8             # demo CT grid (thesis scanner: 0.39 mm, 512 x 512), cropped to the humerus
    ct_slice_mm: 1.5             # [mm] (thesis 1.5)
    pixel_spacing_mm: 0.272      # demo radiographs 2x2 binned (device 0.136 mm)
    imager_pixel_spacing_mm: 0.286 # [mm]
    flag_indications: [CTA, OA]  # indications the n_flagged patients are drawn from
    n_operators: 4               # operators who segmented the radiographs (O1 ... O4)
    operator_noise_mm: {O1: 0.25, O2: 0.3, O3: 0.35, O4: 0.4}   # SD of each operator's click normal to a traced bone outline, true size [mm]
    edge_click_sd_mm: 0.065      # SD of an operator's click perpendicular to an implant edge, image [mm]: BOTH demos (the magnification observers' and the geometry operators' implant-edge clicks, one population); from the published ICC 0.997 (0.991-0.999) at SD 3.24 % (thesis 5.1): 36.6 mm x 3.24 % x sqrt((1-ICC)/ICC) = 0.065 (0.038-0.113) mm with two clicks per edge
    # patient characteristics of the included shoulders, standardised to these mean / SD, clipped to min / max
    age_mean_years: 67.2         # [years]
    age_sd_years: 8.8            # [years]
    age_min_years: 42            # [years]
    age_max_years: 82            # [years]
    bmi_mean: 29.1               # [kg/m2]
    bmi_sd: 5.5                  # [kg/m2]
    bmi_min: 17.7                # [kg/m2]
    bmi_max: 45.8                # [kg/m2]
    # true geometry change (thesis 5.2), standardised over the included shoulders [mm]
    cor_medial_mean_mm: 19.9     # + = medial
    cor_medial_sd_mm: 7.9
    cor_inferior_mean_mm: 6.2    # + = inferior
    cor_inferior_sd_mm: 7.4
    prolongation_mean_mm: 15.2   # axial prolongation before the group calibration (prolongation_group_means_mm)
    prolongation_residual_sd_mm: 5.0   # SD of the individual residual [mm]
    lateral_mean_mm: 11.8        # lateral displacement of the humerus (skewed draw)
    lateral_sd_mm: 4.5
    # anatomy of the synthetic humerus: uniform draws from [min, max]
    head_radius_mm: [21.0, 26.0] # [mm]
    neck_shaft_angle_deg: [128.0, 142.0] # [deg]
    retroversion_deg: [15.0, 35.0] # [deg]
    tuberosity_scale: [0.85, 1.15]   # size factor of the greater tuberosity [-]
    shaft_radius_mm: [11.0, 13.5]    # proximal shaft radius
    shaft_taper: [0.1, 0.3]          # relative taper of the shaft radius over the CT length [-]
    ct_length_mm: 140.0          # humerus in the CT, from the top of the head [mm]
    ct_bone_hu: 800.0            # HU inside bone (soft tissue 0); opensim: cancellous bone and glenoid [HU]
    ct_noise_hu: 12.0            # SD of the CT's noise [HU]
    # opensim anatomy (docs/geometry.md "Demo anatomy"): the template deformed per shoulder, uniform draws from [min, max]
    size_scale: [1.0, 1.15]      # overall scale of the template humerus (head radius 20.2 mm, 326 mm long) [-]
    tuberosity_gap_mm: [0.0, 8.0]  # head apex above the top of the greater tuberosity [mm]
    spherical_cap: true          # the template's articular cap moved onto its sphere (true: the true head centre is exact; false: the OpenSim head as it is, 0.5 mm rms off its sphere) (docs/geometry.md)
    glenoid_gap_mm: [3.0, 5.0]   # joint gap: head surface to the nearest glenoid point on the CT [mm]
    neck_cut_depth_mm: [0.0, 12.0]  # the surgeon's cut: where it crosses the true neck axis, below the articular margin [mm] (opensim; analytic: resection_depth)
    cut_angle_deg: 5.0           # the cut's normal: the neck axis turned by up to this in inclination and in version, each uniform [deg] (opensim)
    head_changes:                # humeral-head changes of the indications, drawn on a share of their shoulders (opensim; src/rtsa/demo/pathology.py, docs/geometry.md)
      cta:                       # cuff-tear arthropathy: femoralisation, superior collapse (Hamada 5)
        indications: [CTA]       # sheet indications that may have it
        share: 0.5               # share of those shoulders drawn with it [-]
        femoralisation_deg: [50.0, 70.0]  # bone outside the head's sphere within this of the superior pole rounded onto it [deg]
        collapse_depth_mm: [1.5, 5.0]     # superior head flattened this far inside the sphere [mm]
        collapse_tilt_deg: [0.0, 20.0]    # that facet's normal: the superior pole tilted this far towards the neck axis [deg]
      oa:                        # osteoarthritis: marginal osteophyte (Samilson-Prieto grades), flattened head
        indications: [OA]
        share: 1.0
        osteophyte_mm: [2.0, 8.0]         # height of the inferior marginal osteophyte (a fifth of it superiorly) [mm]
        flattening_mm: [1.0, 3.0]         # articular surface flattened this far inside the sphere [mm]
        flattening_tilt_deg: [0.0, 20.0]  # that facet's normal: the neck axis tilted this far posteriorly [deg]
    ct_cortical_hu: 1400.0       # HU of the cortical shell [HU]
    ct_cortical_mm: 1.5          # thickness of the cortical shell [mm]
    clavicle_depth_mm: [20.0, 40.0]  # lateral half of the clavicle anterior of the head centre (towards the source) [mm]
    click_spacing_shape: 3.0     # gaps between an operator's clicks ~ Gamma(shape): smaller = more irregular [-]
    collimation_fraction: 0.3    # share of the films collimated on the medial side (cuts the clavicle) [-]
    collimation_medial_mm: [60.0, 110.0]  # distance of that collimation edge medial of the joint, true size [mm]
    # point-source films (projection: point_source; docs/geometry.md "Demo radiographs")
    sid_mm: [1000.0, 1150.0]     # source-image distance, per film (DistanceSourceToDetector) [mm]
    centring_sd_mm: 10.0         # SD of the joint's offset from the nominal central ray, per axis and film [mm]
    centring_fixed_mm: null      # [[pre_x, pre_y], [post_x, post_y]]: these centring errors (image axes, joint plane) instead of the drawn ones [mm]; null = drawn (the centring sensitivity sets it)
    # radiographs: magnification, pose and implant
    magnification_mean_pct: 11.91    # drawn radiographic magnification [%] (thesis 5.1)
    magnification_sd_pct: 3.24   # [%]
    magnification_range_pct: [6.5, 19.0]   # truncation of the drawn magnifications [%]
    postop_ratio_range: [0.95, 1.05]       # (1 + M_post) / (1 + M_pre) [-]
    arm_rotation_deg: [-30.0, 30.0]        # preop arm rotation about the humeral axis vs the CT [deg]
    postop_rotation_change_deg: 20.0       # largest change of that rotation on the postop radiograph [deg]
    abduction_deg: [-4.0, 10.0]            # in-plane rotation of the humerus [deg]
    trunk_rotation_deg: 4.0                # largest in-plane rotation postop vs preop radiograph [deg]
    component_tilt_sd_deg: 2.0             # SD of the humeral component's tilt from the humeral axis [deg]
    anchor_tilt_deg: 10.0                  # largest tilt of the glenosphere anchor from horizontal [deg]
    resection_depth: [0.27, 0.33]          # resection plane from the head centre along the neck axis [head radii]
    rows: 1100                   # radiograph size [pixels]
    columns: 900                 # [pixels]
    contour_points_humerus: 80   # points an operator clicks along the humerus
    contour_points_clavicle: 60  # ... and along the clavicle
    only_shoulders: []           # write only these shoulder ids (small test cohorts); [] = all

magnification:                   # stage 1: radiographic magnification (thesis 4.1, 5.1; docs/magnification.md)
  true_diameter_mm: 36.6         # humeral body of the SMR reverse component (no. 1352.20.010)
  spacing_tag: PixelSpacing      # PixelSpacing (as the thesis) or ImagerPixelSpacing
  spacing_fallback: true         # use the other spacing tag, converted, when the chosen one is absent
  device_correction: 1.0515      # ImagerPixelSpacing / PixelSpacing of the device, when the file has no factor
  main_observer: main            # observer who read every image (the cohort's values)
  icc_include_main_observer: false # main observer also joins the independent observers in the ICC
  min_points_per_edge: 2         # fewest points that define an edge line
  max_edge_angle_deg: 5.0        # edges further from parallel than this are an exclusion
  alpha: 0.05                    # significance level [-]
  effect_size_min_df: 10         # below this df the Welch t-test's Cohen's d carries a caution (as cohort.effect_sizes.min_df: Hedges' J, 8 % bias at df 10) [-]
  readings: manual               # the cohort's reading per image: manual (the main observer, as the thesis) | auto (the detector) | auto_where_missing (the main observer, else the detector)
  auto_observer: auto            # observer name of the automatic reading in per_image.tsv
  autoread:                      # automatic reading of the implant's edges (docs/magnification.md)
    magnification_range_pct: [-5.0, 40.0]  # magnifications the edge pair's width may correspond to [%]
    body_height_mm: [30.0, 38.0] # heights of the humeral body [mm]: the search's band is 0.8 x the lowest, a straight stretch longer than the highest (+5 mm, magnified) is not the body (docs/magnification.md, "Demo films", on the source)
    search_width_px: 12          # the search runs on the film reduced by block means until the narrowest body is this wide [pixels]
    search_angle_step_deg: 6.0   # step of the search's orientations [deg] (the full-resolution fit finds the exact one)
    candidates: 6                # the best bands of the search measured at full resolution, best first [-]
    profile_step_mm: 0.5         # spacing of the edge profiles along the edges [mm]
    smoothing_px: 2.0            # Gaussian smoothing of each profile [pixels]
    ransac_residual_px: 1.0      # largest distance of an inlier from the parallel pair [pixels]
    ransac_trials: 300           # random samples of the parallel-pair RANSAC
    min_edge_length_mm: 20.0     # shortest straight stretch of each edge [mm] (the lowest body is 30 mm)
    max_edge_gap_mm: 6.0         # an edge's straight stretch ends at a gap between its points longer than this [mm]
    max_edge_sagitta_px: 0.6     # largest bow of a parabola through an edge's points over its stretch [pixels]; more: a curved edge (a glenosphere, a bone)
    max_rms_px: 0.8              # largest RMS distance of the inliers from their edge line [pixels]
    max_edge_blur_mm: 0.5        # largest blur (SD) of the edge-profile model [mm]; above: refused (motion)
    min_contrast: 1.5            # smallest step of each edge, in pixel-noise SDs [-]
    min_confidence: 0.5          # below it the image is left to the manual readers [-]
    enabled: true                # false: the automatic reader does not run (readings must be manual): no autoread.tsv readings, its agreement "not computable" and Fig. 108 says so

plausibility:                    # ranges a clinician accepts; outside them: a recorded exclusion with the value, or an error (docs/reliability.md)
  magnification_pct: [-5.0, 40.0]  # one reading's magnification [%]; outside = reading excluded (e.g. points in mm)
  height_cm: [120.0, 220.0]      # body height in the sheets [cm]; outside = image / shoulder excluded (e.g. metres)
  weight_kg: [30.0, 250.0]       # body weight [kg]
  age_years: [18.0, 110.0]       # age [years]
  image_field_mm: [50.0, 500.0]  # a radiograph's longer side from its pixel spacing [mm]: detectors and cassettes run from 18 x 24 to 43 x 43 cm, exports may be cropped to the joint; outside this the spacing is in another unit (cm, inch, um; the data check, target `check`, flags it)
  coordinate_margin_deg: 10.0    # kinematics may leave the OpenSim model's coordinate range by this much [deg]; further = error naming file and column

msk:                             # stage 5: muscle geometry, Hill-type models, GH joint load (docs/msk.md)
  trials:                        # trial id -> motion (files: data.msk.trial_pattern)
    abd01: abduction             # abduction | flexion | shrug
    abd02: abduction
    abd03: abduction
    flx01: flexion
    flx02: flexion
    flx03: flexion
    shrug01: shrug
    shrug02: shrug
    shrug03: shrug
  states:                        # model state -> list of edits of the model (anatomical = none)
    anatomical: []               # no edits
  load_states: [anatomical]      # states whose joint load this stage solves
  x_axis:                        # frame grid and figure x axis per motion (thesis 4.3, Tab. 8)
    abduction: arm_elevation     # arm_elevation (thesis: vertical vs GH centre -> hand centre of mass, 90 = arm horizontal) | shoulder_elv (GH coordinate) [deg] | cor_displacement [mm]
    flexion: arm_elevation
    shrug: cor_displacement
  step:                          # grid step of the x axis (raising phase), [deg] or [mm]
    shoulder_elv: 1.0            # [deg]
    arm_elevation: 1.0           # [deg]
    cor_displacement: 1.0        # [mm]
  max_frames: 0                  # >0 keeps that many evenly spread grid frames per trial (tests)
  arm_bodies: [humerus, ulna, radius, hand] # bodies whose force equilibrium gives the GH reaction
  muscle_table: config/muscles.tsv      # Tab. 9
  segment_table: config/segments.tsv    # Tab. 10
  muscle_parameters: table       # table (Tab. 9, generic lengths; the thesis) | table_scaled (Tab. 9's lengths scaled to the model's musculotendon lengths) | model (the .osim file's scaled values)
  segment_masses: table          # table (Tab. 10) | model (the .osim file's masses)
  equilibrium_coordinates: [clav_prot, clav_elev, scapula_abduction, scapula_elevation,
                            scapula_upward_rot, scapula_winging, plane_elv, shoulder_elv, axial_rot]   # generalised forces the muscles balance
  models: [haeufle, thelen, mclean, geyer] # muscle models solved (haeufle | thelen | mclean | geyer)
  reference_model: thelen        # the model of Fig. 85-90
  solver:                        # muscle redundancy solver (thesis 4.5)
    activation_min: 0.0          # lower activation bound [-]
    activation_max: 1.0          # upper activation bound [-]
    tendon: elastic              # elastic | rigid
    passive_fibre: true          # PEE force included in the active analysis
    max_outer_iterations: 30     # sequential QP steps per frame
    activation_tol: 1.0e-6       # stop when activations change less [-]
    residual_tol_Nm: 1.0e-3      # equilibrium residual [N m] below which a frame counts as converged
    reserve_optimal_force_Nm: 1.0 # reserve actuator per equilibrium coordinate: torque per unit control [N m]; 0 = none
    reserve_weight: 1.0          # cost of a reserve's control^2 relative to a muscle's activation^2 [-]
    reserve_flag_fraction: 0.05  # a frame whose reserve torque exceeds this fraction of the gravity torque is flagged [-]
  variants:                      # the three largest disagreements with the thesis solved again, one setting changed at a time (results/msk/variants.tsv, docs/msk.md "Variants of the settings"); values are the project's existing options, never fitted
    table_scaled: {key: muscle_parameters, value: table_scaled}   # Tab. 9's lengths scaled to the model's musculotendon lengths
    model_parameters: {key: muscle_parameters, value: model}      # the .osim file's subject-scaled values
    no_reserves: {key: solver.reserve_optimal_force_Nm, value: 0.0} # muscles alone (an infeasible frame is counted, not dropped)
    cheap_reserves: {key: solver.reserve_weight, value: 0.01}    # reserves 100 x cheaper than the default weight 1
    activation_floor: {key: solver.activation_min, value: 0.01}  # the model's min_control (Tab. 9 column model_min_control)
    shoulder_elv: {key: x_axis, value: shoulder_elv}             # 90 deg read on the model's GH coordinate instead of the thesis's elevation angle
  muscle_models:                 # constants of the Hill-type models (thesis 4.4; [-] unless named); schema has their meaning
    thelen:                      # Thelen 2003, eqs. 10, 17, 27
      gamma: 0.45                # CE shape factor
      k_pe: 5.0                  # PEE exponential shape factor
      eps0_m: 0.6                # young adults (0.5 old)
      eps0_t: 0.04               # tendon strain at F_max
      k_toe: 3.0                 # tendon toe shape factor
      f_toe: 0.33                # normalised force at the toe-linear transition
      eps_toe_factor: 0.609      # eps_toe / eps0_t
      k_lin_factor: 1.712        # k_lin eps0_t
      source: "Thelen 2003 J Biomech Eng 125:70; thesis 4.4" # quoted in docs and report
    mclean:                      # McLean 2003, eqs. 12, 19, 20, 29
      w: 1.0                     # CE width
      f_min_N: 10.0              # minimum CE force [N]
      pee_slack: 1.0             # l_CE_slack / l_CE_opt
      eps_iso: 0.04              # tendon strain at F_max (k_SEE = 625 F_max / l_slack^2)
      source: "McLean et al. 2003 J Biomech Eng 125:864; thesis 4.4"
    geyer:                       # Geyer 2003/2010, eqs. 13, 21, 30
      w: 0.56                    # CE width
      c_remaining: 0.05          # c = ln(0.05): F_CE(l_opt (1 +- w)) = 0.05 F_max
      w_pee: 0.56                # PEE width
      eps_ref: 0.04              # tendon reference strain (F_SEE = F_max)
      source: "Geyer et al. 2003 Proc R Soc B 270:1183; Geyer & Herr 2010 IEEE TNSRE 18:263"
    haeufle:                     # Haeufle 2014, eqs. 9, 14-16, 22-26 (quasi-static: no SDE, no velocity)
      dW_asc: 0.35               # CE width, ascending limb
      dW_des: 0.35               # CE width, descending limb
      nu_ce_asc: 3.0             # CE exponent, ascending limb
      nu_ce_des: 1.5             # CE exponent, descending limb
      L_pee0: 0.95               # thesis Fig. 64 (Haeufle et al. 2014 Table 1: 0.9)
      nu_pee: 2.5                # PEE exponent
      F_pee: 2.0                 # PEE force / F_max at l_opt (1 + dW_des)
      dU_see_nll: 0.0425         # relative SEE stretch at the non-linear-linear transition
      dU_see_l: 0.017            # relative additional SEE stretch of the linear part
      dF_see0_rel: 0.4           # dF_SEE0 / F_max (568 N / 1420 N)
      source: "Haeufle et al. 2014 J Biomech 47:1531, Table 1 / ESM muscle_param_mus01.m (Moerl 2012, Guenther 2007)"
  curves:                        # Fig. 64-68
    muscle: DeltoideusScapula_M  # muscle of the curves (model name)
    l_ce_range: [0.4, 1.8]       # l_CE / l_CE_opt
    strain_max: 0.08             # tendon strain range of Fig. 68
    points: 281                  # samples per curve
  figure_trial:                  # trial of Fig. 82-87 per motion
    abduction: abd01
    flexion: flx01
    shrug: shrug01
  body_mass_kg: 52.0             # body mass the loads are given in percent of [kg]: the model's and trials' subject (thesis 4.3: female, 26 y, 162 cm, 52 kg; Seth et al. 2019); Tab. 10's arm masses are Wu et al. 2016's reference arm
  published:                     # the published findings beside the regenerated values (results/{msk,surgery}/published_comparison.tsv)
    approx_rel: 0.25             # "about X" agrees when within this fraction of X [-]
    negligible_pct: 10.0         # a change of the mean load below this is "negligible" / "slight" [%]
    trials_spread_rel: 0.25      # "the trials agree": spread of the trials' mean loads below this fraction of their mean [-]
    angle_tolerance_deg: 2.0     # "at 90 deg of abduction": the frame nearest the angle, if within this of it [deg]
    tie_rel: 0.05                # "X highest, Y lowest": two values within this fraction of each other are a tie, not an order (our judging choice, not the thesis's) [-]
    reserve_dominated_fraction: 0.5 # an active frame whose reserve torque exceeds this fraction of the gravity torque (what the joint needs there) is reserve-dominated: left out of the comparisons' peaks and means, counted in the row (our rule, not the thesis's: the reserves, not the muscles, carry such a frame) [-]
  opensim_comparison:            # on-demand target msk_opensim_comparison (not in `all`)
    trials: [abd01, flx01, shrug01] # trials compared
    model: thelen                # our muscle model compared with OpenSim
    convergence_tolerance: 1.0e-6 # StaticOptimization convergence criterion [-]
    max_frames: 0                # >0 limits the frames per trial (tests)

cohort:                          # stage 4: cohort statistics of the geometry change (thesis 4.7, 5.2; docs/cohort.md)
  alpha: 0.05                    # significance level; CIs are (1 - alpha) [-]
  outcome: prolongation_axial_mm # "humerus prolongation" of the t-tests, ANOVAs and Pearson r (thesis 5.2)
  descriptive: [cor_medial_mm, cor_inferior_mm, prolongation_axial_mm, prolongation_lateral_mm,
                prolongation_total_mm, change_medial_mm, change_inferior_mm, change_total_mm]   # mean, SD, range, Shapiro-Wilk (Fig. 73, 74) [mm]
  cohens_d: t_to_d               # t_to_d (2t/sqrt(df), reproduces the thesis) | unpooled | pooled
  ttests:                        # Welch t-tests of the outcome, difference = first group - second
    sex: {column: sex, groups: [F, M]}
    side: {column: side, groups: [L, R]}
    glenosphere: {column: glenosphere, groups: [concentric, eccentric]}
  anova:                         # one-way ANOVA + Tukey HSD; groups below min_group_size (at least 2: a group of one has no variance) stay in the plot only
    indication: {column: indication, min_group_size: 2, order: [CTA, OA, OCD, PA, PTD, RA]} # order: level order of tables and figures ([] = sorted)
    surgeon: {column: surgeon, min_group_size: 2, order: []}
  pearson: [age_years, bmi_kg_m2, height_cm, weight_kg] # predictors correlated with the outcome (Fig. 80)
  correlation_matrix: [age_years, height_cm, weight_kg, bmi_kg_m2, cor_medial_mm, cor_inferior_mm,
                       prolongation_axial_mm, prolongation_lateral_mm, prolongation_total_mm, change_total_mm]   # Fig. 81
  effect_sizes:                  # word thresholds on |d| and |r|; Cohen (1988) as effectsize::interpret_* "cohen1988"
    source: "Cohen (1988), as effectsize::interpret_cohens_d / interpret_r rules = 'cohen1988' (R report package)"
    cohens_d: [0.2, 0.5, 0.8]    # very small < 0.2 <= small < 0.5 <= medium < 0.8 <= large
    r: [0.1, 0.3, 0.5]           # very small < 0.1 <= small < 0.3 <= moderate < 0.5 <= large
    min_df: 10                   # below this df (t-test, ANOVA residual, r's n - 2) a sentence's effect size carries a caution: Cohen's d overstates the effect by 1/J - 1 (Hedges 1981, J = 1 - 3/(4 df - 1)): 8 % at df 10, more below, and its CI spans most of the scale [-]
  histogram_bin_mm: 2.5          # bin width of Fig. 73 and 74 [mm]

surgery:                         # stage 6: virtual RTSA and the safe zone (thesis 4.6, 5.5-5.6; docs/surgery.md)
  parameters:                    # the RTSA state's COR shift and humerus displacement
    source: auto                 # auto (cohort means if the statistics table exists or a rule makes it, else fixed) | cohort | fixed
    statistics: results/cohort/statistics.tsv # cohort statistics table read by source auto | cohort
    fixed:                       # thesis's cohort means [mm]
      cor_medial_mm: 19.9        # + = medial
      cor_inferior_mm: 6.2       # + = inferior
      prolongation_axial_mm: 15.2 # + = distal
      prolongation_lateral_mm: 11.8 # + = lateral
  removed_muscles: [Subscapularis_S, Subscapularis_M, Subscapularis_I, Supraspinatus_P, Supraspinatus_A, BIC_long] # muscle paths removed in no_rc, RTSA and grid states
  cor_carry_wraps: []            # scapula wrap objects moved with the COR ([] = only the joint centre moves)
  model: thelen                  # muscle model of every comparison and of the safe zone
  comparison_trials:             # trial per motion of Fig. 91-100
    abduction: abd01
    flexion: flx01
    shrug: shrug01
  safe_zone:                     # safe zone of humerus prolongation (thesis 4.6, 5.6)
    trials:                      # trial per motion of the grid (Fig. 101-106)
      abduction: abd01
      flexion: flx01
    prolongation_mm: {start: -10.0, stop: 40.0, step: 5.0} # humerus prolongation grid [mm]
    lateral_mm: {start: -20.0, stop: 20.0, step: 5.0}    # negative = medial; must contain 0
    angles_deg: [30.0, 60.0, 90.0] # elevation angles of the grid [deg] (x axis msk.x_axis)
    angle_tolerance_deg: 2.0     # an angle beyond the raising phase's maximum by less than this is taken at the maximum
    contour_levels: 12           # filled contour levels of Fig. 101-106
  fig107:                        # muscle forces in active abduction for two prolongations (COR at RTSA position)
    prolongations_mm: [0.0, cohort]   # [mm], or `cohort` = the RTSA state's prolongation
    lateral_mm: 0.0              # lateral shift of both Fig. 107 states [mm]

geometry:                        # stage 2: per-shoulder geometry (thesis 4.2.3-4.2.10; docs/geometry.md)
  bone_threshold_hu: 400.0       # bone threshold of the CT segmentation [HU] (thesis 4.2.3)
  mesh_nodes: 10000              # quadric edge collapse target (thesis 10 000)
  surface_level: threshold       # where the CT surface lies between bone and soft tissue: half_maximum (half way from the soft tissue to the local cortical maximum: where bone fills half a voxel) | threshold (at bone_threshold_hu, thesis: outside the bone by a fifth of a voxel) (docs/geometry.md)
  head_band_mm: 25.0             # sphere fit: points within this of the top of the head [mm] (the trimmed method's starting set)
  sphere_method: trimmed         # articular sphere: trimmed (robust: outliers of the band dropped) | band (every band node, thesis)
  sphere_keep_fraction: 0.5      # trimmed, stage 1: least trimmed squares over this fraction of the band [-] (tolerates up to 50 % non-articular nodes)
  sphere_trim_k: 3.0             # trimmed, stage 2: band nodes beyond this many robust SDs (1.4826 MAD) of the residuals are outliers [-]
  sphere_trim_floor_mm: 0.05     # trimmed: residuals below this are never outliers [mm] (exact meshes have MAD ~ 0)
  sphere_normal_max_deg: 30.0    # trimmed and the margin cut: surface normal within this of the radial direction [deg]; null = normals not used
  sphere_max_iterations: 100     # trimmed: at most this many refits per stage [-]
  segmentation_unit: px          # unit of the segmentation CSVs' X, Y: px | mm (Fiji on a calibrated DICOM); the sheet's segmentation_unit column overrides per shoulder
  stl_orientation: rotate        # an STL in the sheet's ct column whose long axis is not z or whose head is not at the top: rotate (logged) | refuse (input error)
  distal_band_mm: [10.0, 20.0]   # axis: mean of the points this far from the distal end
  rotation_increment_deg: 5.0    # 72 views
  magnification_range_pct: []    # empty = observed min/max of results/magnification/statistics.tsv
  magnification_step_pct: 0.5    # step of the magnification scan [%]
  clavicle_ratio_range: [0.90, 1.10] # mutual magnification scan of the clavicle fit [-] (thesis 90-110 %, 4.2.8)
  clavicle_ratio_step: 0.01      # step of the clavicle scan [-] (thesis 1 %)
  clavicle_refine_step: 0.001    # finer step around the best clavicle ratio [-]; null = no refinement
  postop_magnification: clavicle # postop scale = preop magnification and clavicle ratio | scan
  postop_model: resected         # postop contour vs the model with its head resected (resection_rule) | full
  resection_rule: fitted         # resected model: fitted (a plane cut whose level and inclination the postoperative fit finds, docs/geometry.md) | articular (the head = nodes within articular_tolerance_mm of the sphere; thesis) | margin (plane at the articular margin, normal to the neck axis)
  cut_level_range: [-0.5, 1.0]   # fitted: the cut's levels searched, head radii below the head centre (negative: above it) [-]
  cut_level_step: 0.15           # fitted: step of the level scan [head radii]
  cut_neck_shaft_angle_deg: 135.0  # fitted: the cuts' family turned about this from the distal humeral axis towards the head (the thesis's neck-shaft angle of its virtual cut, the adult mean); null = the normal of the articular margin's rim (docs/geometry.md)
  cut_angle_range_deg: [-20.0, 20.0]  # fitted: the cut normal turned from the estimated neck axis within this, in the plane of the neck and humeral axes (+ = larger neck-shaft angle) [deg]
  resection_offset_mm: 0.0       # margin rule: cut plane this far beyond the articular margin towards the shaft [mm] (negative: towards the head)
  postop_view_window_deg: 30.0   # postop views within this of the preop view (thesis 4.2.2 selection)
  view_selection: joint          # joint (the preop/postop view pair within the window with the larger IoU sum, docs/geometry.md) | preop (thesis: the best preop view, the postop within the window of it)
  contour_outline: hull          # compare hull with hull | segmented
  search: pruned                 # pruned | exhaustive (same optimum, see docs/geometry.md)
  eccentric_offset_mm: 4.0       # inferior offset of the eccentric glenosphere [mm] (thesis 4.2.9)
  fixed_magnification_pct: null  # [%] both radiographs at this M instead of the scan; null = scan (sensitivity Tab. 4 sets it)
  fixed_clavicle_ratio: null     # [-] postop -> preop image scale instead of the clavicle scan; null = scan (Tab. 5 sets it)
  articular_tolerance_mm: 1.5    # model nodes this close to the fitted sphere are articular surface [mm] (both resection rules)
  model_resection_depth: null    # articular rule: [head radii] also cut this far below the centre, normal to the neck axis; null = articular surface only
  keep_views: 6                  # views kept after the coarse pass of the pruned search
  min_axis_angle_deg: 10.0       # smallest angle between the implant axes [deg]; below it the edges are an input error (thesis 4.2.9)
  min_iou_humerus: 0.85          # humerus fits below this IoU do not converge -> exclusion [-]
  min_iou_clavicle: 0.8          # clavicle fits below this IoU do not converge -> exclusion [-]
  min_contour_points: 8          # fewest points of a segmented contour; fewer is an input error
  parallax:                      # beyond the thesis: clavicle plane -> joint plane on point-source films (docs/geometry.md "Parallax correction")
    correct: false               # false = the thesis's method (one magnification for clavicle and joint); true = map both films' clavicle contours to the joint plane (needs DistanceSourceToDetector in every film: a film without it is an input error)
    clavicle_depth_mm: 20.0      # population depth of the traced clavicle (its lateral ~2/3) anterior of the glenohumeral centre, towards the source of an AP film [mm] (docs/geometry.md "Parallax correction": why 20)

verification:                    # stage 3: virtual surgery, Tab. 2 (thesis 4.2.11; docs/verification.md)
  n_shoulders: 5                 # included shoulders of the geometry sheet, seeded draw
  seed: 4211                     # seed of numpy.random.default_rng for the draw
  virtual_cut: model_margin      # the virtual osteotomy of the preop contour: model_margin = a line through the articular margin of the model the postop fit uses (geometry.resection_rule), projected with the fitted preop pose; neck_line = the fixed line below (the thesis's description)
  neck_resection_depth: 0.3      # neck_line: the cut this far below the fitted head centre along the neck axis, towards the shaft [head radii]
  neck_shaft_angle_deg: 135.0    # neck_line: the neck axis at this angle from the fitted humeral axis, towards medial [deg]
  margin_outline_tolerance_mm: 0.5 # model_margin: the resected model's outline more than this inside the full model's (and within the head's circle) is the cut across the articular surface [mm]
  published_mean_mm:             # the thesis's Tab. 2 means over its five virtual surgeries [mm] (thesis 4.2.11, Tab. 2; docs/sources.md), shown beside ours, never a target
    inferior_shift: -0.67
    medial_shift: 0.07
    d_T: 1.61

sensitivity:                     # stage 3: one setting varied at a time, Tab. 3-7, Fig. 51-55 (thesis 4.2.12)
  n_shoulders: 3                 # included shoulders drawn for the analyses
  seed: 4212                     # seed of the draw
  analyses: [rotation, magnification, ratio, sphere_area, nodes] # analyses that `all` builds
  cache_scans: true              # reuse byte-identical humerus scans, clavicle fits and contour fits within a job (same results, faster)
  grids:                         # values of each analysis
    rotation: [18, 24, 30, 36, 45, 72, 120, 180, 360]            # increments to the full circle
    magnification: [80, 85, 87, 90, 93, 95, 100, 105]            # contour scale 100/(1+M/100) [%]
    ratio: [91, 94, 95, 97, 100, 102, 103, 104, 106, 109, 112, 115]   # clavicle mutual magnification [%]
    sphere_area: [5, 10, 15, 20, 25, 30, 35, 40, 50, 60, 80, 100]     # band from the top of the head [mm]
    nodes: [60000, 45000, 30000, 15000, 10000, 8000]             # mesh node count
    resection: [0.5, 1.0, 1.5, 2.0, 3.0, 4.0]                    # articular tolerance of the resected postop model [mm] (not in analyses: on demand)
    centring: [0, 10, 20, 40, 60]                                # demo only: the postop film's joint this far from the preop film's centring, point-source films [mm] (target `centring`)
  centring_direction: [1.0, 0.0]   # image (x, y) direction of that centring difference (normalised) [-]
  centring_in_document: false      # true: `all` builds the centring analysis (demo only, ~5 s CPU per shoulder and film version) and the document has its chapter; false: only `snakemake centring`

figures:                         # style shared by every figure
  preset: double_column          # name of the preset in presets (width and font size)
  presets:                       # width [mm], base font size [pt]
    single_column: {width_mm: 85.0, font_size_pt: 7.0}
    double_column: {width_mm: 170.0, font_size_pt: 8.0}
  aspect: 0.62                   # height / width [-]
  dpi: 300                       # raster resolution [dots per inch]
  formats: [pdf, png]            # pdf | png | svg; png is required (the report embeds it)
  palette: ["#1f4e79", "#c0504d", "#4f8a3c", "#e69f00", "#7f5fa8", "#56b4e9", "#6b6b6b", "#d55e00"]  # colour cycle (hex)

report:                          # stage 7: the dissertation document (docs/report.md)
  pdf: true                      # also write results/report/dissertation.pdf (WeasyPrint)
  raw_inputs_depth: 2            # the document lists the raw inputs per folder, at most this many levels below each raw-input folder (2: one row per demo shoulder; 0: one per raw-input folder) [levels]; every file's SHA-256 is in results/report/raw_inputs.tsv

uncertainty:                     # on demand (target `uncertainty`): each shoulder's measurement uncertainty by Monte Carlo (docs/uncertainty.md)
  in_document: false             # true: `all` builds it and the document has its chapter; false: only `snakemake uncertainty`
  draws: 20                      # perturbed segmentations refitted per shoulder [-]
  seed: 4216                     # seed of numpy.random.default_rng, with a hash of the shoulder id
  level: 0.95                    # level of each shoulder's interval (percentile points of the draws) and of the coverage CIs [-]
  components: [cor_medial_mm, cor_inferior_mm, prolongation_axial_mm, prolongation_lateral_mm] # outputs given an interval (geometry outputs) [mm]
  contour_noise_mm: 0.35         # SD of a traced humerus / clavicle outline point normal to the outline, true size [mm] (about 1.3 pixels of 0.27 mm)
  edge_noise_mm: null            # SD of an implant-edge click perpendicular to the edge, image [mm]; null = the magnification observers' pooled scatter about their edges (results/uncertainty/edge_noise.tsv)
  view_window_steps: 1           # refits search the default preoperative view +- this many views (geometry.rotation_increment_deg) [-]; 0 = the default view (docs/uncertainty.md)
  magnification_window_steps: 3  # refits scan the default preoperative magnification +- this many geometry.magnification_step_pct [-]
  clavicle_window_steps: 2       # ... and the default clavicle ratio +- this many geometry.clavicle_ratio_step [-]
  jitter_grid: true              # shift each draw's magnification grid by a uniform phase of +- half a step (the grid's quantisation enters the spread)
  method_error: virtual_surgery  # none: intervals of the annotation noise only | virtual_surgery: + the RMS of the converged virtual surgeries' apparent displacement (results/verification/virtual_surgery.tsv) | sensitivity: + the spread of method_error_analyses about each patient's default (results/sensitivity/<analysis>.tsv) [docs/uncertainty.md]
  coverage_factor: welch_satterthwaite  # k of the reported interval value +- k sqrt(SD_draws^2 + SD_method^2): welch_satterthwaite = Student t at the Welch-Satterthwaite effective degrees of freedom (GUM, JCGM 100:2008, G.4; draws - 1 and the method error's dof) | normal = the normal quantile z [docs/uncertainty.md]
  method_error_analyses: [rotation, nodes]  # with method_error: sensitivity: the analyses whose spread is the method error: settings the method could equally run with (the view grid, the mesh density); not magnification / ratio (forced off the fit) nor sphere_area (bands up to 100 mm, past the head) [-]

patients:                        # each measured shoulder's own virtual RTSA at the safe zone's postures (beyond the thesis; docs/patients.md); the edits, trials, angles and muscle model are surgery's
  in_document: true              # true: `all` builds it and the document has its chapter (about 13 % of a cold run's CPU, docs/patients.md); false: only `snakemake patients`
  posture: {motion: abduction, angle_deg: 60.0, mode: active} # the posture whose predicted load change the chapter's statistics test (one of surgery.safe_zone's trials and angles)

study:                           # a study folder's run (docs/own-study.md)
  active: false                  # true: a stage whose data are not configured is absent from the run and the document, not run on the demo (data.<section>.demo: true asks for the demo); set by the workflow when the working directory holds study.yaml
