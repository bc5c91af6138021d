$schema: "https://json-schema.org/draft/2020-12/schema"
title: msk - muscle geometry, Hill-type muscle models and glenohumeral load (stage 5)
type: object
additionalProperties: false
definitions:
  axis:
    type: string
    enum: [shoulder_elv, arm_elevation, cor_displacement]
  positive: {type: number, exclusiveMinimum: 0}
required: [trials, states, load_states, x_axis, step, max_frames, arm_bodies, muscle_table,
           segment_table, muscle_parameters, segment_masses, equilibrium_coordinates, models,
           reference_model, solver, muscle_models, curves, figure_trial, body_mass_kg, published,
           opensim_comparison, variants]
properties:
  trials:
    type: object
    description: "Trial id -> motion (abduction, flexion or shrug)."
    additionalProperties: {type: string, enum: [abduction, flexion, shrug]}
    minProperties: 1
  states:
    type: object
    description: "Model state -> ordered list of model edits ({type: <edit>, ...}); anatomical = []."
    additionalProperties:
      type: array
      items:
        type: object
        required: [type]
        properties:
          type: {type: string}
  load_states:
    type: array
    items: {type: string}
    description: States whose joint load is solved by this stage.
  x_axis:
    type: object
    additionalProperties: false
    description: "x axis of the frame grid and of the figures per motion: arm_elevation (the thesis's elevation angle, 4.3 / Tab. 8: between the vertical and the line from the GH centre of rotation to the hand's centre of mass; 90 deg = arm horizontal) [deg], shoulder_elv (the GH coordinate of the model) [deg], cor_displacement (vertical GH centre displacement from the first sample) [mm]."
    required: [abduction, flexion, shrug]
    properties:
      abduction: {$ref: "#/definitions/axis"}
      flexion: {$ref: "#/definitions/axis"}
      shrug: {$ref: "#/definitions/axis"}
  step:
    type: object
    additionalProperties: false
    description: "Grid step of each x axis on the raising phase [deg] or [mm]."
    required: [shoulder_elv, arm_elevation, cor_displacement]
    properties:
      shoulder_elv: {type: number, exclusiveMinimum: 0}
      arm_elevation: {type: number, exclusiveMinimum: 0}
      cor_displacement: {type: number, exclusiveMinimum: 0}
  max_frames:
    type: integer
    minimum: 0
    description: "If > 0, keep only this many evenly spread grid frames per trial (small test runs)."
  arm_bodies:
    type: array
    items: {type: string}
    minItems: 1
    description: Bodies whose force equilibrium gives the glenohumeral reaction.
  muscle_table:
    type: string
    description: "Tab. 9: muscle, group, f_max_N [N], l_opt_m [m], l_slack_m [m], pennation_deg [deg]."
  segment_table:
    type: string
    description: "Tab. 10: body, mass_kg [kg]; bodies not listed keep the model's mass."
  body_mass_kg:
    type: number
    exclusiveMinimum: 0
    description: "Body mass [kg] whose weight (m g) the loads are given in percent of (the subject of the model and trials)."
  variants:
    type: object
    description: "The three largest disagreements with the thesis (load at 90 deg of abduction, flexion against abduction, the RTSA state in flexion) solved again with the reference model, active, each variant changing one setting of this section from the run's (results/msk/variants.tsv; docs/msk.md). Variant name -> the setting and its value; never a fitted value."
    additionalProperties:
      type: object
      additionalProperties: false
      required: [key, value]
      properties:
        key:
          type: string
          enum: [muscle_parameters, x_axis, solver.reserve_optimal_force_Nm, solver.reserve_weight,
                 solver.activation_min, solver.activation_max]
          description: "The msk setting the variant changes (x_axis: the elevation angle the load at 90 deg is read on, arm_elevation or shoulder_elv)."
        value:
          type: [string, number]
          description: "Its value in this variant (a muscle_parameters source, an x axis, or a number in the solver key's unit)."
  published:
    type: object
    additionalProperties: false
    description: "Judging the published findings (thesis 5.3-5.6) beside the regenerated values; reports only, never a target."
    required: [approx_rel, negligible_pct, trials_spread_rel, angle_tolerance_deg, tie_rel, reserve_dominated_fraction]
    properties:
      approx_rel: {type: number, exclusiveMinimum: 0, description: "'About X' agrees when the value is within this fraction of X [-]."}
      negligible_pct: {type: number, exclusiveMinimum: 0, description: "A change of the mean load below this is negligible / slight [%]."}
      trials_spread_rel: {type: number, exclusiveMinimum: 0, description: "The trials agree when the spread (max - min) of their mean loads is below this fraction of their mean [-]."}
      reserve_dominated_fraction: {type: number, exclusiveMinimum: 0, description: "An active frame whose reserve torque exceeds this fraction of the projected gravity torque of its posture (the torque the joint needs) is reserve-dominated: left out of the published comparisons' peaks and means and counted in the row [-]."}
      tie_rel: {type: number, minimum: 0, description: "Two values within this fraction of each other are a tie: a statement that one is the highest or lowest reads 'tie' there, neither yes nor no [-]."}
      angle_tolerance_deg: {type: number, minimum: 0, description: "A load 'at' an elevation angle (joint-load chapter) is the one at the frame nearest it, when that frame is within this of the angle; else no value [deg]."}
  muscle_parameters:
    type: string
    enum: [table, table_scaled, model]
    description: "Muscle parameters: table (Tab. 9, the thesis's generic lengths), table_scaled (Tab. 9's optimal fibre and tendon slack lengths scaled per muscle to the model's musculotendon length at optimum, l_opt cos(alpha) + l_slack) or model (the .osim file's subject-scaled values)."
  segment_masses:
    type: string
    enum: [table, model]
    description: Segment masses from the table (Tab. 10) or from the model.
  equilibrium_coordinates:
    type: array
    items: {type: string}
    minItems: 1
    description: Coordinates whose generalised forces muscles must balance (elbow and thorax are held by their joints).
  models:
    type: array
    items: {type: string, enum: [haeufle, thelen, mclean, geyer]}
    minItems: 1
  reference_model:
    type: string
    enum: [haeufle, thelen, mclean, geyer]
    description: Muscle model of Fig. 85-90.
  solver:
    type: object
    additionalProperties: false
    required: [activation_min, activation_max, tendon, passive_fibre, max_outer_iterations,
               activation_tol, residual_tol_Nm, reserve_optimal_force_Nm, reserve_weight,
               reserve_flag_fraction]
    properties:
      activation_min: {type: number, minimum: 0, maximum: 1, description: "Lower activation bound [-]."}
      activation_max: {type: number, minimum: 0, maximum: 1, description: "Upper activation bound [-]."}
      tendon: {type: string, enum: [elastic, rigid]}
      passive_fibre: {type: boolean, description: "Include the PEE force in the active analysis."}
      max_outer_iterations: {type: integer, minimum: 1, description: "Sequential QP steps per frame."}
      activation_tol: {type: number, exclusiveMinimum: 0, description: "Stop when activations change less [-]."}
      residual_tol_Nm: {type: number, exclusiveMinimum: 0, description: "Largest equilibrium residual of a converged frame [N m]."}
      reserve_optimal_force_Nm: {type: number, minimum: 0, description: "Reserve actuator (ideal torque) per equilibrium coordinate: torque per unit control [N m]; 0 = no reserves."}
      reserve_weight: {type: number, exclusiveMinimum: 0, description: "Weight of a reserve's control^2 in the cost, relative to a muscle's activation^2 [-]."}
      reserve_flag_fraction: {type: number, minimum: 0, description: "A frame whose reserve torque norm exceeds this fraction of the norm of the posture's gravity torque is flagged (reserve_flag) [-]."}
  muscle_models:
    type: object
    additionalProperties: false
    description: Constants of the four Hill-type models (docs/sources.md, section Muscle models); source says where they come from.
    required: [thelen, mclean, geyer, haeufle]
    properties:
      thelen:
        type: object
        additionalProperties: false
        required: [gamma, k_pe, eps0_m, eps0_t, k_toe, f_toe, eps_toe_factor, k_lin_factor, source]
        properties:
          gamma: {type: number, exclusiveMinimum: 0, description: "CE shape factor [-]."}
          k_pe: {type: number, exclusiveMinimum: 0, description: "PEE exponential shape factor [-]."}
          eps0_m: {type: number, exclusiveMinimum: 0, description: "Passive fibre strain at F_max [-]."}
          eps0_t: {type: number, exclusiveMinimum: 0, description: "Tendon strain at F_max [-]."}
          k_toe: {type: number, exclusiveMinimum: 0, description: "Tendon toe shape factor [-]."}
          f_toe: {type: number, exclusiveMinimum: 0, description: "Normalised force at the toe-linear transition [-]."}
          eps_toe_factor: {type: number, exclusiveMinimum: 0, description: "eps_toe / eps0_t [-]."}
          k_lin_factor: {type: number, exclusiveMinimum: 0, description: "k_lin eps0_t [-]."}
          source: {type: string}
      mclean:
        type: object
        additionalProperties: false
        required: [w, f_min_N, pee_slack, eps_iso, source]
        properties:
          w: {type: number, exclusiveMinimum: 0, description: "CE width [-]."}
          f_min_N: {type: number, minimum: 0, description: "Minimum CE force [N]."}
          pee_slack: {type: number, exclusiveMinimum: 0, description: "PEE slack length / l_opt [-]."}
          eps_iso: {type: number, exclusiveMinimum: 0, description: "Tendon strain at F_max [-]."}
          source: {type: string}
      geyer:
        type: object
        additionalProperties: false
        required: [w, c_remaining, w_pee, eps_ref, source]
        properties:
          w: {type: number, exclusiveMinimum: 0, description: "CE width [-]."}
          c_remaining: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, description: "F_CE / F_max at l_opt (1 +- w) [-]; c = ln of it."}
          w_pee: {type: number, exclusiveMinimum: 0, description: "PEE width [-]."}
          eps_ref: {type: number, exclusiveMinimum: 0, description: "Tendon reference strain, F_SEE = F_max [-]."}
          source: {type: string}
      haeufle:
        type: object
        additionalProperties: false
        required: [dW_asc, dW_des, nu_ce_asc, nu_ce_des, L_pee0, nu_pee, F_pee, dU_see_nll, dU_see_l,
                   dF_see0_rel, source]
        properties:
          dW_asc: {type: number, exclusiveMinimum: 0, description: "CE width, ascending limb [-]."}
          dW_des: {type: number, exclusiveMinimum: 0, description: "CE width, descending limb [-]."}
          nu_ce_asc: {type: number, exclusiveMinimum: 0, description: "CE exponent, ascending limb [-]."}
          nu_ce_des: {type: number, exclusiveMinimum: 0, description: "CE exponent, descending limb [-]."}
          L_pee0: {type: number, exclusiveMinimum: 0, description: "PEE rest length / l_opt [-]."}
          nu_pee: {type: number, exclusiveMinimum: 0, description: "PEE exponent [-]."}
          F_pee: {type: number, exclusiveMinimum: 0, description: "PEE force / F_max at l_opt (1 + dW_des) [-]."}
          dU_see_nll: {type: number, exclusiveMinimum: 0, description: "Relative SEE stretch at the non-linear-linear transition [-]."}
          dU_see_l: {type: number, exclusiveMinimum: 0, description: "Relative additional SEE stretch of the linear part [-]."}
          dF_see0_rel: {type: number, exclusiveMinimum: 0, description: "SEE force at the transition / F_max [-]."}
          source: {type: string}
  curves:
    type: object
    additionalProperties: false
    description: Force-length curves of Fig. 64-68.
    required: [muscle, l_ce_range, strain_max, points]
    properties:
      muscle: {type: string}
      l_ce_range: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 2, maxItems: 2, description: "l_CE / l_CE_opt [-]."}
      strain_max: {type: number, exclusiveMinimum: 0, description: "Largest tendon strain of Fig. 68 [-]."}
      points: {type: integer, minimum: 10}
  figure_trial:
    type: object
    additionalProperties: false
    description: Trial shown in Fig. 82-87 per motion.
    required: [abduction, flexion, shrug]
    properties:
      abduction: {type: string}
      flexion: {type: string}
      shrug: {type: string}
  opensim_comparison:
    type: object
    additionalProperties: false
    description: "On-demand target msk_opensim_comparison: OpenSim StaticOptimization + JointReaction against our solver."
    required: [trials, model, convergence_tolerance, max_frames]
    properties:
      trials: {type: array, items: {type: string}}
      model: {type: string, enum: [haeufle, thelen, mclean, geyer]}
      convergence_tolerance: {type: number, exclusiveMinimum: 0, description: "StaticOptimization convergence criterion [-]."}
      max_frames: {type: integer, minimum: 0, description: "If > 0, frames per trial (tests)."}
