# Structure of the dissertation (rtsa.report.targets.HTML). A results table is named by its
# contract, <stage>.<NAME> (rtsa.<stage>.targets.NAME, e.g. magnification.ICC; a patterned one
# with its wildcards: verification.SENS_TABLE(analysis=rotation)), never by its path: in
# `requires`, `tables`, `flows`, `sentences`, a gallery's `index` and the texts. Texts are Jinja
# templates rendered with
#   cfg("a.b")                       a value of the effective config
#   value(table, column, **match)    one cell of a results table (digits=N to format)
#   n_rows(table, **match)           the number of matching rows of a results table
#   path(table)                      the table's file (to cite it)
# and then read as reStructuredText. No literal result belongs here: every number comes
# from the config or from a results table. A chapter whose `requires` tables are missing is
# replaced by a statement of what is missing (`missing`). A chapter's figures are those of the
# figure registry (rtsa.figures.registry) whose stage is the chapter's id.
title: "Clinical biomechanics of reverse total shoulder arthroplasty: radiographic magnification, musculoskeletal geometry and glenohumeral joint load"

chapters:
  - id: magnification
    title: Radiographic magnification in the shoulder joint region
    thesis: "4.1, 5.1"
    requires:
      - magnification.STATISTICS
      - magnification.ICC
      - magnification.EXCLUSIONS
      - magnification.COHORT
    missing: "the magnification study has not been run"
    method: |
      The diameter of the cylindrical humeral body of the implant (true diameter
      {{ cfg("magnification.true_diameter_mm") }} mm) was measured on each anteroposterior
      radiograph as the mean perpendicular distance between the lines fitted to the points
      clicked on its lateral and medial edges, converted to millimetres with the DICOM tag
      ``{{ cfg("magnification.spacing_tag") }}``, and the magnification factor computed as
      M = (measured / true - 1) x 100 %. Edges more than {{ cfg("magnification.max_edge_angle_deg") }} deg
      from parallel, or with fewer than {{ cfg("magnification.min_points_per_edge") }} points, were
      excluded. {% set icc = value("magnification.ICC", "icc", name="icc_2_1") %}{% if icc == icc %}Inter-observer agreement is the ICC(2,1) over the
      {{ value("magnification.ICC", "n_targets", name="icc_2_1") }} radiographs read by
      {{ value("magnification.ICC", "n_raters", name="icc_2_1") }} observers.{% else %}Inter-observer
      agreement (ICC(2,1)) was not computable (the agreement table says why).{% endif %} The cohort
      analysis uses the main observer's readings; tests at alpha = {{ cfg("magnification.alpha") }}.
    parameters:
      - magnification.true_diameter_mm
      - magnification.spacing_tag
      - magnification.spacing_fallback
      - magnification.device_correction
      - magnification.main_observer
      - magnification.icc_include_main_observer
      - magnification.min_points_per_edge
      - magnification.max_edge_angle_deg
      - magnification.alpha
      - magnification.readings
      - magnification.auto_observer
    flows:
      - cohort: magnification.COHORT
        exclusions: magnification.EXCLUSIONS
        id: image_id
        whole_item_column: observer
        unit_in: radiographs
        unit_out: patients
    sentences:
      - file: magnification.ICC
      - file: magnification.STATISTICS
        name: [magnification, shapiro_wilk, welch_t_sex, ols_weight_height, pearson_weight, pearson_height]
    tables:
      - title: "Inter-observer agreement, ICC(2,1)"
        file: magnification.ICC
        columns: [icc, ci_low, ci_high, F, df1, df2, p, n_targets, n_raters, main_observer_included]
      - title: Statistics of the radiographic magnification
        file: magnification.STATISTICS
        columns: [name, groups, n, estimate, sd, min, max, statistic, df1, p, ci_low, ci_high]
      - title: "Automatic reading of the implant's edges: agreement with the observers [percentage points] (beyond the thesis)"
        file: magnification.AGREEMENT_AUTO
        optional: true
        columns: [name, raters, n_targets, icc, ci_low, ci_high, bias, loa_low, loa_high]
      - title: "Validation on the demo cohort: measured minus true magnification [percentage points]"
        file: magnification.VALIDATION
        optional: true
        where: {row: summary}
        columns: [observer, n, mean_error_pct, sd_error_pct, mae_pct, max_abs_error_pct]
      - title: "Validation of the automatic reading by imaging condition on the demo films: films readable and read, error of the readings [percentage points], films unreadable on purpose and refused"
        file: magnification.VALIDATION_CONDITIONS
        optional: true
        columns: [condition, level, n_readable, n_read, read_fraction, mean_error_pct, mae_pct, max_abs_error_pct, n_unreadable, n_unreadable_refused, n_refused_without_reason]

  - id: geometry
    title: Changes in musculoskeletal geometry after RTSA
    thesis: "4.2, 5.2"
    requires:
      - geometry.COHORT
      - geometry.EXCLUSIONS
    missing: "the per-patient geometry stage has not been run"
    method: |
      Per shoulder, the preoperative CT was segmented and meshed, a sphere fitted to the humeral
      head, the mesh projected in rotation increments about the humeral axis, and the
      pre- and postoperative radiographic contours fitted to the projections; the implant's centre
      of rotation, the clavicle registration and the shoulder complex give the COR shift d_COR,
      the humerus prolongation d_H and the total change d_T.
    flows:
      - cohort: geometry.COHORT
        exclusions: geometry.EXCLUSIONS
        id: shoulder_id
        unit_in: shoulders
        unit_out: shoulders analysed
        count_out_column: patient_id
        unit_out_groups: patients
    tables:
      - title: "Per shoulder of the cohort: COR shift and humerus prolongation [mm] (all columns in {{ path('geometry.COHORT') }})"
        file: geometry.COHORT
        columns: [shoulder_id, patient_id, side, indication, cor_medial_mm, cor_inferior_mm, prolongation_axial_mm, prolongation_lateral_mm, change_total_mm]
      - title: "Shoulders left out of the cohort: the stage that left each out and why ({{ path('geometry.EXCLUSIONS') }}; their numbers are not results)"
        file: geometry.EXCLUSIONS
        columns: [shoulder_id, patient_id, stage, reason]
      - title: "Validation on the demo cohort: measured minus true [mm] (all columns in {{ path('geometry.VALIDATION') }})"
        file: geometry.VALIDATION
        optional: true
        columns: [shoulder_id, cor_medial_mm_error, cor_inferior_mm_error, prolongation_axial_mm_error, prolongation_lateral_mm_error, prolongation_total_mm_error, change_medial_mm_error, change_inferior_mm_error, change_total_mm_error]
        rename: {cor_medial_mm_error: cor_medial, cor_inferior_mm_error: cor_inferior, prolongation_axial_mm_error: prolongation_axial, prolongation_lateral_mm_error: prolongation_lateral, prolongation_total_mm_error: prolongation_total, change_medial_mm_error: change_medial, change_inferior_mm_error: change_inferior, change_total_mm_error: change_total}
    galleries:
      - index: geometry.FIGURE_INDEX   # the gallery job's files, <shoulder>.<format>: its PNGs
        images: file
        label: stem
        caption: >-
          The shoulder complex of every shoulder (thesis Fig. 48-49), both states in the frame of the
          preoperative radiograph at true size [mm]: clavicle and humerus contours before (blue,
          green) and after RTSA (orange, red), the fitted humerus models (dashed), the implant axes
          (dotted), and the three points: the preoperative centre of rotation (green dot), the
          postoperative centre of rotation (blue dot) and the preoperative centre's position in the
          postoperative state (red dot). Arrows: d_COR (blue), the shift of the centre of rotation,
          preoperative to postoperative; d_H (red), the displacement of the humerus, postoperative
          centre to the preoperative centre's new position (prolongation along the humeral axis and
          lateral shift); d_T (green), the total change, d_COR + d_H. A title in red marks a shoulder
          the cohort leaves out (its numbers are not results). The files of each (PNG and vector
          PDF) are listed in {{ path('geometry.FIGURE_INDEX') }}.

  - id: verification
    title: Verification and sensitivity of the geometry method
    thesis: "4.2.11, 4.2.12"
    requires:
      - verification.VIRTUAL_SURGERY
    missing: "the verification needs the per-patient geometry stage"
    method: |
      Virtual surgeries: for shoulders drawn with a seed, the "postoperative" radiograph is made
      from the preoperative one by removing the humeral head in silico, without any implant
      displacement, and the unchanged method is run; the expected lengthening is zero.
      Sensitivity analyses vary one setting at a time on seeded shoulders and report d_T; a fit
      that does not converge is shown as a dash.

      Beside the thesis: its Tab. 2 gives, over its five virtual surgeries, a mean inferior shift of
      {{ cfg("verification.published_mean_mm.inferior_shift") }} mm, a mean medial shift of
      {{ cfg("verification.published_mean_mm.medial_shift") }} mm and a mean d_T of
      {{ cfg("verification.published_mean_mm.d_T") }} mm; this run's
      {{ n_rows("verification.VIRTUAL_SURGERY", row="patient") }} virtual surgeries give
      {{ value("verification.VIRTUAL_SURGERY", "inferior_shift_mm", digits=2, row="mean") }} mm,
      {{ value("verification.VIRTUAL_SURGERY", "medial_shift_mm", digits=2, row="mean") }} mm and
      {{ value("verification.VIRTUAL_SURGERY", "d_T_mm", digits=2, row="mean") }} mm (the MEAN row of
      Table 2).
    tables:
      - title: "Tab. 2 Virtual surgeries: inferior and medial shift and total change d_T [mm]"
        file: verification.VIRTUAL_SURGERY
        columns: [label, shoulder_id, inferior_shift_mm, medial_shift_mm, d_T_mm, n, converged, prolongation_axial_mm, prolongation_lateral_mm, view_preop_deg, view_postop_deg]
      - title: "Tab. 3 Sensitivity to the rotation increment"
        file: verification.SENS_TABLE(analysis=rotation)
        optional: true
      - title: "Tab. 4 Sensitivity to a fixed humerus magnification"
        file: verification.SENS_TABLE(analysis=magnification)
        optional: true
      - title: "Tab. 5 Sensitivity to the preoperative-postoperative magnification ratio"
        file: verification.SENS_TABLE(analysis=ratio)
        optional: true
      - title: "Tab. 6 Sensitivity to the sphere-fit area"
        file: verification.SENS_TABLE(analysis=sphere_area)
        optional: true
      - title: "Tab. 7 Sensitivity to the mesh node count"
        file: verification.SENS_TABLE(analysis=nodes)
        optional: true

  - id: centring
    title: Sensitivity to the films' centring difference
    thesis: "beyond the thesis (the limitation stated in 4.2.12)"
    when: sensitivity.centring_in_document
    requires:
      - verification.CENTRING_TABLE
    missing: "the centring analysis runs on the demo only (it reads the demo's ground truth): target `centring`"
    method: |
      The thesis names as a limitation that the glenohumeral joint is not always directly under the
      X-ray source. On the shoulders drawn for the sensitivity analyses, the demo's films are made
      again with a point source, the preoperative film centred and the postoperative film's joint
      moved by {{ cfg("sensitivity.grids.centring") }} mm from it, and the method is run on each
      version without (the thesis's method) and with the parallax correction between the clavicle
      plane and the joint plane (the population clavicle depth
      {{ cfg("geometry.parallax.clavicle_depth_mm") }} mm, and as its ceiling the demo's true depth);
      the errors are against each version's ground truth, the orthographic films (the thesis's
      projection model) are the reference (docs/verification.md).
    parameters:
      - sensitivity.grids.centring
      - sensitivity.centring_direction
      - geometry.parallax.clavicle_depth_mm
    tables:
      - title: "Mean error and mean absolute error of the COR shift and prolongation against the centring difference [mm]"
        file: verification.CENTRING_TABLE

  - id: cohort
    title: Cohort statistics of the geometry change
    thesis: "4.7, 5.2"
    requires:
      - cohort.STATISTICS
      - cohort.TUKEY_INDICATION
      - cohort.TUKEY_SURGEON
      - cohort.CORRELATIONS
    missing: "the cohort statistics need {{ path('geometry.COHORT') }} from the geometry stage"
    method: |
      The outcome of the group comparisons is ``{{ cfg("cohort.outcome") }}``. Welch two-sample
      t-tests with Cohen's d (method ``{{ cfg("cohort.cohens_d") }}``; size words after
      {{ cfg("cohort.effect_sizes.source") }}, thresholds {{ cfg("cohort.effect_sizes.cohens_d") }}),
      one-way ANOVA with Tukey's HSD (groups with fewer than
      {{ cfg("cohort.anova.surgeon.min_group_size") }} shoulders are left out of the surgeon
      comparison and kept in its plot), and Pearson correlations; alpha = {{ cfg("cohort.alpha") }}.
    parameters:
      - cohort.outcome
      - cohort.cohens_d
      - cohort.alpha
      - cohort.anova
      - cohort.pearson
    sentences:
      - file: cohort.STATISTICS
    tables:
      - title: Statistics of the geometry change
        file: cohort.STATISTICS
        columns: [name, groups, statistic, df1, df2, p, estimate, ci_low, ci_high, effect_size, es_ci_low, es_ci_high]
      - title: "Tukey HSD: prolongation by indication"
        file: cohort.TUKEY_INDICATION
      - title: "Tukey HSD: prolongation by surgeon"
        file: cohort.TUKEY_SURGEON

  - id: msk
    title: Glenohumeral joint load in the anatomical shoulder
    thesis: "4.3-4.5, 5.3-5.4"
    requires:
      - msk.SUMMARY
      - msk.TAB08
      - msk.TAB09
      - msk.TAB10
      - msk.PUBLISHED
    missing: >-
      no musculoskeletal model was configured or found (config data.msk.model_dir =
      '{{ cfg("data.msk.model_dir") }}'; the model and trials are the SimTK project
      "thoracoscapular", CC BY 4.0)
    method: |
      Muscle geometry (musculotendon lengths, moment arms about the actuated shoulder
      coordinates, force directions) was exported from the OpenSim model
      ``{{ cfg("data.msk.model_file") }}`` for every trial; four Hill-type muscle models (Haeufle
      2014, Thelen 2003, McLean 2003, Geyer 2003/2010) resolve the muscle redundancy
      quasi-statically by minimising the sum of squared activations under equilibrium of the
      generalised forces, active (gravity, optimised activations) and passive (no activation, no
      gravity); the glenohumeral reaction force follows from the force equilibrium of the arm.
      One reserve actuator per equilibrium coordinate (optimal force
      {{ cfg("msk.solver.reserve_optimal_force_Nm") }} N m, weight {{ cfg("msk.solver.reserve_weight") }})
      lets every frame be solved; its torque is reported per frame and coordinate, and a frame whose
      reserve exceeds {{ cfg("msk.solver.reserve_flag_fraction") }} of the gravity torque is flagged.
      Elevation is the thesis's angle (4.3, Tab. 8): between the vertical and the line from the
      glenohumeral centre of rotation to the hand's centre of mass, 90 deg with the arm horizontal
      (x axis per motion: {{ cfg("msk.x_axis") }}). Loads in percent body weight refer to
      {{ cfg("msk.body_mass_kg") }} kg, the subject of the model and trials. Table 8's descriptions
      are the thesis's (the motion "to 90 deg"); the recorded trials go on overhead, to the maximum
      elevation in the column arm_elevation_max_deg, and the raising phase analysed is the whole
      rise to that maximum, so a load "at 90 deg" is a frame inside the trial, not its end.

      **How agreement is judged** (config ``msk.published``; the published-findings table's
      columns *basis* and *rule* give each row's). A value "about X" agrees when it is within
      {{ "%g" | format(100 * cfg("msk.published.approx_rel")) }} % of X; a change of the mean load
      below {{ cfg("msk.published.negligible_pct") }} % is "negligible" or "slight", one above it
      "notable" or "significant" (one subject: no statistical test); the trials of a motion agree
      when the spread of their mean loads is at most {{ "%g" | format(100 * cfg("msk.published.trials_spread_rel")) }} %
      of their mean; two values within {{ "%g" | format(100 * cfg("msk.published.tie_rel")) }} % of
      each other are a tie, so a statement that one model or posture is the highest reads "tie"
      there, neither yes nor no; a load "at 90 deg" is the frame nearest the thesis's elevation
      angle within {{ cfg("msk.published.angle_tolerance_deg") }} deg. An active frame whose reserve
      torque exceeds {{ "%g" | format(100 * cfg("msk.published.reserve_dominated_fraction")) }} % of the
      gravity torque of its posture (the torque the joint needs there) is reserve-dominated: the
      reserve actuators, not the muscles, carry it; such frames are left out of the peaks, means and
      values at an angle compared here, and a row that met them says how many. A verdict is "yes" only when
      every part of the statement holds; a part the rule does not test (such as "significantly")
      is named in the rule. The basis names the trials, the statistic (peak or mean over the
      raising phase, value at an angle) and the model; where this chapter and the other comparison chapter
      give the same quantity on different bases (the load at 90 deg of abduction: the mean of the
      abduction trials here, one trial in the safe-zone grid), both bases are named.
    sentences:
      - file: msk.VARIANTS
        optional: true
    tables:
      - title: "Tab. 8 Motions"
        file: msk.TAB08
        columns: [trial, motion, description, x_axis, frames, x_min, x_max, arm_elevation_max_deg, cor_displacement_max_mm, duration_raising_s]
      - title: "Tab. 9 Muscle parameters"
        file: msk.TAB09
        columns: [muscle, label, group, f_max_N, l_opt_m, l_slack_m, pennation_deg, vdh_bundles, excluded_rtsa, parameter_source]
      - title: "Tab. 10 Segment masses"
        file: msk.TAB10
      - title: "Joint load per trial, model and mode (convergence, reserve use, residual, solver time)"
        file: msk.SUMMARY
        columns: [model, trial, mode, frames, converged, reserve_flagged, max_reserve_Nm, max_reserve_fraction, peak_R_N, peak_R_pct_bw, x_at_peak, mean_R_N, solve_cpu_ms_per_frame]
      - title: "Published finding | regenerated value | agrees? (thesis 5.3-5.4 and discussion; the results files each row read are in {{ path('msk.PUBLISHED') }})"
        file: msk.PUBLISHED
        columns: [finding, thesis, published, regenerated, agrees, basis, rule, note, thesis_reason]
      - title: "Variants of the settings: the three largest disagreements with the thesis, one setting changed at a time ({{ value('msk.VARIANTS', 'basis', variant='default') }})"
        file: msk.VARIANTS
        columns: [variant, setting, abduction_90_N, abduction_90_trials, abduction_peak_N, flexion_peak_N, flexion_over_abduction, rtsa_flexion_change_pct, not_converged, reserve_dominated, max_reserve_fraction, cpu_s]
        digits: 2
        optional: true
      - title: "Muscle-parameter settings: active frames the muscles cannot carry without reserve actuators"
        file: msk.FEASIBILITY
        where: {trial: [all]}
        optional: true
      - title: "Against OpenSim's StaticOptimization and JointReaction"
        file: msk.OPENSIM_COMPARISON
        optional: true

  - id: surgery
    title: Virtual RTSA and the safe zone of humerus prolongation
    thesis: "4.6, 5.5-5.6"
    requires:
      - surgery.STATES
      - surgery.COMPARISON_SUMMARY
      - surgery.SAFE_ZONE
      - surgery.PUBLISHED
    missing: "the virtual RTSA needs the joint-load stage (a musculoskeletal model)"
    method: |
      Model states are copies of the OpenSim model edited by code: without subscapularis,
      supraspinatus and the long head of biceps (no_rc); and the RTSA state, with the
      glenohumeral centre of rotation shifted medially and inferiorly and the humerus displaced
      along and perpendicular to its long axis (values and their source in the states table).
      The safe zone is the set of humerus prolongations and lateralisations whose joint load stays
      below the anatomical load at the same angle.

      **How agreement is judged** (config ``msk.published``; the published-findings table's
      columns *basis* and *rule* give each row's). A value "about X" agrees when it is within
      {{ "%g" | format(100 * cfg("msk.published.approx_rel")) }} % of X; a change of the mean load
      below {{ cfg("msk.published.negligible_pct") }} % is "negligible" or "slight", one above it
      "notable" or "significant" (one subject: no statistical test); the trials of a motion agree
      when the spread of their mean loads is at most {{ "%g" | format(100 * cfg("msk.published.trials_spread_rel")) }} %
      of their mean; two values within {{ "%g" | format(100 * cfg("msk.published.tie_rel")) }} % of
      each other are a tie, so a statement that one model or posture is the highest reads "tie"
      there, neither yes nor no; a load "at 90 deg" is the frame nearest the thesis's elevation
      angle within {{ cfg("msk.published.angle_tolerance_deg") }} deg. An active frame whose reserve
      torque exceeds {{ "%g" | format(100 * cfg("msk.published.reserve_dominated_fraction")) }} % of the
      gravity torque of its posture (the torque the joint needs there) is reserve-dominated: the
      reserve actuators, not the muscles, carry it; such frames are left out of the peaks, means and
      values at an angle compared here, and a row that met them says how many. A verdict is "yes" only when
      every part of the statement holds; a part the rule does not test (such as "significantly")
      is named in the rule. The basis names the trials, the statistic (peak or mean over the
      raising phase, value at an angle) and the model; where this chapter and the other comparison chapter
      give the same quantity on different bases (the load at 90 deg of abduction: the mean of the
      abduction trials here, one trial in the safe-zone grid), both bases are named.
    tables:
      - title: "Model states and the source of their parameters (the safe-zone grid states and every state's edits in {{ path('surgery.STATES') }})"
        file: surgery.STATES
        where: {kind: [no_rc, rtsa, fig107, grid_reference]}
        columns: [state, kind, cor_medial_mm, cor_inferior_mm, prolongation_axial_mm, prolongation_lateral_mm, removed_muscles, parameter_source]
      - title: "Joint load before and after (peak and mean over the motion)"
        file: surgery.COMPARISON_SUMMARY
      - title: "Safe zone: largest prolongation below the anatomical load [mm]"
        file: surgery.SAFE_ZONE
        columns: [motion, angle_deg, mode, anatomical_R_N, largest_prolongation_lat0_mm, best_lateral_mm, largest_prolongation_best_mm, not_converged, reserve_flagged, parameter_source]
      - title: "Published finding | regenerated value | agrees? (thesis 5.5-5.6 and conclusions; the results files each row read are in {{ path('surgery.PUBLISHED') }})"
        file: surgery.PUBLISHED
        columns: [finding, thesis, published, regenerated, agrees, basis, rule, note, thesis_reason]

  - id: uncertainty
    title: Each shoulder's measurement uncertainty
    thesis: "beyond the thesis"
    when: uncertainty.in_document
    requires:
      - uncertainty.COHORT
      - uncertainty.SUMMARY
      - uncertainty.STATISTICS
    missing: "the uncertainty target needs the geometry stage and the magnification study's annotations"
    method: |
      The annotation noise is propagated into each shoulder's geometry change by Monte Carlo:
      {{ cfg("uncertainty.draws") }} draws per shoulder, each moving every traced humerus and
      clavicle outline point along its normal (SD {{ cfg("uncertainty.contour_noise_mm") }} mm, true
      size) and every implant-edge click perpendicular to its edge (SD
      {{ value("uncertainty.SUMMARY", "edge_noise_mm", digits=3, component=cfg("cohort.outcome")) }} mm:
      the magnification study's observers' scatter about the edges unless configured), then refitting
      the shoulder warm-started from its own solution (magnification window
      +-{{ cfg("uncertainty.magnification_window_steps") }} steps, its grid shifted per draw:
      {{ cfg("uncertainty.jitter_grid") }}). Intervals are the {{ cfg("uncertainty.level") }} percentile
      intervals of the draws; they hold the annotation noise, not the method's bias
      (docs/uncertainty.md).
    parameters:
      - uncertainty.draws
      - uncertainty.contour_noise_mm
      - uncertainty.edge_noise_mm
      - uncertainty.level
      - uncertainty.components
    tables:
      - title: "Intervals per component (each shoulder's in {{ path('uncertainty.COHORT') }})"
        file: uncertainty.SUMMARY
      - title: "The cohort's t-tests of the outcome across the draws"
        file: uncertainty.STATISTICS
      - title: "Demo: coverage of the intervals (fraction of shoulders whose interval holds the true value)"
        file: uncertainty.COVERAGE
        optional: true

  - id: patients
    title: Each patient's own virtual RTSA
    thesis: "beyond the thesis"
    when: patients.in_document
    requires:
      - patients.LOADS
      - patients.EXACT_VS_GRID
      - patients.SUMMARY
      - patients.STATISTICS
      - patients.SENTENCES
      - patients.CARD_LINKS
    missing: "the patients target needs the geometry, joint-load and virtual-RTSA stages"
    method: |
      Every measured shoulder of the cohort gets its own model state: the virtual RTSA's edits
      (the same removed muscles) with the shoulder's own medial and inferior COR shift and its
      own humerus prolongation and lateralisation, instead of the cohort means. Each state is
      solved at the safe zone's postures (the grid's trials and angles, the elevation angle of
      msk.x_axis) with the {{ cfg("surgery.model") }} muscle model; the reference is the
      anatomical load of the same model and posture, and a shoulder lies inside the safe zone
      when its load is at or below it (the safe-zone chapter's rule). The safe-zone grid
      (computed at the cohort-mean COR shift) is interpolated at each shoulder's prolongation and
      lateralisation and set beside the exact solve. The predicted load change at
      {{ cfg("patients.posture.motion") }} {{ cfg("patients.posture.angle_deg") }} deg
      ({{ cfg("patients.posture.mode") }}) is tested against the measured geometry and the
      cohort's variables with the cohort statistics' code. One generic model, scaled to one
      subject, stands in for every patient: the loads say what each measured reconstruction does
      to that model, not what the patient's own muscles do (docs/patients.md).

      One page per shoulder (printable): {{ value("patients.CARD_LINKS", "text", name="cards") }}.
    parameters:
      - surgery.model
      - surgery.removed_muscles
      - surgery.safe_zone.angles_deg
      - patients.posture
    sentences:
      - file: patients.SENTENCES
    tables:
      - title: "Outside the safe zone: each shoulder and posture whose own load is above the anatomical one (every shoulder and posture in {{ path('patients.LOADS') }})"
        file: patients.LOADS
        where: {inside: "False", mode: active}
        columns: [shoulder_id, motion, angle_deg, R_N, anatomical_R_N, ratio, R_pct_bw, cor_medial_mm, cor_inferior_mm, prolongation_axial_mm, prolongation_lateral_mm, reserve_flag]
      - title: "Per posture: shoulders outside the safe zone and the cohort-mean grid's error (% of the anatomical load; each shoulder in {{ path('patients.EXACT_VS_GRID') }})"
        file: patients.SUMMARY
      - title: "Statistics of the predicted load change"
        file: patients.STATISTICS
        columns: [name, groups, n, statistic, df1, df2, p, estimate, ci_low, ci_high, effect_size]
