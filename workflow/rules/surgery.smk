# Stage 6: virtual RTSA and the safe zone of humerus prolongation (thesis 4.6, 5.5-5.6).
# See docs/surgery.md. Model states are edit lists of rtsa.surgery.edits, written with their
# parameters (and the source of the RTSA numbers) to results/surgery/states.tsv; muscle paths and
# joint load run the msk stage's scripts (msk_geometry.py, msk_load.py) on those states, all
# full-trial states in one job each (docs/performance.md). The msk stage's model, trials, tables
# and solver settings come through rtsa.surgery.targets.
SURG = surgery_targets
SURG_MSK_CFG = config["msk"]
SURG_CFG = config["surgery"]
SURG_FULL_JOBS = SURG.full_jobs(config)  # (state, trial) of the full-trial exports


rule surgery_states:
    """Every model state of the stage with its edits and the source of the RTSA numbers."""
    input:
        statistics=SURG.statistics_input(config),
    output:
        report(SURG.STATES, caption="../report/surgery_states.rst", category="5.5 Virtual RTSA"),
    log:
        "logs/surgery/states.log",
    benchmark:
        "benchmarks/surgery/states.tsv"
    priority: RES.PRIORITY_CRITICAL_PATH
    localrule: True
    threads: 1
    resources:
        mem_mb=RES.MEM_SMALL_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    params:
        cfg=SURG.state_config(config),
    script:
        "../scripts/surgery_states.py"


rule surgery_geometry:
    """Muscle geometry of the full trials of every RTSA-related model state (no_rc, rtsa, Fig. 107),
    one job (each export ~0.5 s, a job's start-up ~1 s)."""
    input:
        model=SURG.model_file(config),
        trials=SURG.full_trial_files(config),
        states=SURG.STATES,
    output:
        SURG.full_geometry_outputs(config),
    log:
        "logs/surgery/geometry.log",
    benchmark:
        "benchmarks/surgery/geometry.tsv"
    priority: RES.PRIORITY_CRITICAL_PATH
    group:
        RES.GROUP_MSK
    threads: 1
    resources:
        mem_mb=RES.MEM_MEDIUM_MB,
        runtime=RES.runtime_min(RES.MSK_GEOMETRY_S * len(SURG_FULL_JOBS)),
    params:
        **SURG.full_geometry_params(config),
        jobs=SURG_FULL_JOBS,
        max_frames=SURG_MSK_CFG["max_frames"],
        arm_bodies=SURG_MSK_CFG["arm_bodies"],
        coordinate_margin_deg=config["plausibility"]["coordinate_margin_deg"],
    script:
        "../scripts/msk_geometry.py"


rule surgery_load:
    """Active and passive GH load of every RTSA-related state and trial (surgery.model), one job."""
    input:
        geometry=SURG.full_geometry_outputs(config),
        muscles=SURG.MSK_MUSCLES,
        segments=SURG.MSK_SEGMENTS,
    output:
        SURG.full_load_outputs(config),
    log:
        "logs/surgery/load.log",
    benchmark:
        "benchmarks/surgery/load.tsv"
    priority: RES.PRIORITY_CRITICAL_PATH
    group:
        RES.GROUP_MSK
    threads: 1
    resources:
        mem_mb=RES.MEM_MEDIUM_MB,
        runtime=RES.runtime_min(RES.MSK_LOAD_S * len(SURG_FULL_JOBS)),
    params:
        **SURG.solver_params(config),
        jobs=SURG_FULL_JOBS,
        models=[SURG_CFG["model"]],
        tables=lambda w: SURG.LOAD,  # a pattern the script fills in
    script:
        "../scripts/msk_load.py"


# --------------------------------------------------------------------------- safe-zone grid
# the grid's rows and its reference spread over RES.GRID_GEOMETRY_JOBS jobs (rtsa.surgery.targets.grid_geometry_parts)
for _k, _part in enumerate(SURG.grid_geometry_parts(config, RES.GRID_GEOMETRY_JOBS), start=1):

    rule:
        name:
            f"surgery_grid_geometry_{_k}"
        input:
            model=SURG.model_file(config),
            trials=SURG.grid_trial_files(config),
            states=SURG.STATES,
        output:
            SURG.grid_part_outputs(_part),
        log:
            f"logs/surgery/grid/geometry_{_k}.log",
        benchmark:
            f"benchmarks/surgery/grid/geometry_{_k}.tsv"
        priority: RES.PRIORITY_CRITICAL_PATH
        group:
            RES.GROUP_GRID
        threads: 1
        resources:
            mem_mb=RES.MEM_MEDIUM_MB,
            runtime=RES.runtime_min(RES.GRID_ROW_S * SURG.grid_part_rows(config, _part)),
        params:
            **SURG.grid_angles(config),
            jobs=SURG.grid_part_jobs(_part),
            x_axis=SURG.grid_x_axes(config),
            arm_bodies=SURG_MSK_CFG["arm_bodies"],
        script:
            "../scripts/surgery_grid_geometry.py"


rule surgery_grid_load:
    """Active and passive GH load of every grid state and of the reference at the angles, one trial."""
    input:
        geometry=SURG.grid_load_geometry(config),
        states=SURG.STATES,
        muscles=SURG.MSK_MUSCLES,
        segments=SURG.MSK_SEGMENTS,
    output:
        SURG.GRID_TRIAL_LOAD,
    log:
        "logs/surgery/grid_load_{gtrial}.log",
    benchmark:
        "benchmarks/surgery/grid_load_{gtrial}.tsv"
    wildcard_constraints:
        gtrial="|".join(SURG.grid_trials(config)),
    priority: RES.PRIORITY_CRITICAL_PATH
    threads: 1
    resources:
        mem_mb=RES.MEM_SMALL_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    params:
        **SURG.solver_params(config),
        model=SURG_CFG["model"],
        motions=SURG_MSK_CFG["trials"],
    script:
        "../scripts/surgery_grid_load.py"


rule surgery_safe_zone:
    """The grid table of all trials, and the largest prolongation below the anatomical load per
    motion, angle and mode."""
    input:
        loads=expand(SURG.GRID_TRIAL_LOAD, gtrial=SURG.grid_trials(config)),
    output:
        grid=report(SURG.GRID_LOAD, caption="../report/surgery_grid_load.rst", category="5.6 Safe zone"),
        safe_zone=report(SURG.SAFE_ZONE, caption="../report/surgery_safe_zone.rst", category="5.6 Safe zone"),
    log:
        "logs/surgery/safe_zone.log",
    benchmark:
        "benchmarks/surgery/safe_zone.tsv"
    localrule: True
    threads: 1
    resources:
        mem_mb=RES.MEM_SMALL_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    script:
        "../scripts/surgery_safe_zone.py"


# --------------------------------------------------------------------------- comparisons
rule surgery_comparison:
    """Before (anatomical) against after (no_rc, rtsa) per motion and mode, and a summary."""
    input:
        anatomical=SURG.comparison_loads(config, "anatomical"),
        no_rc=SURG.comparison_loads(config, "no_rc"),
        rtsa=SURG.comparison_loads(config, "rtsa"),
    output:
        no_rc=report(SURG.comparison("no_rc"), caption="../report/surgery_comparison.rst", category="5.5 Virtual RTSA"),
        rtsa=report(SURG.comparison("rtsa"), caption="../report/surgery_comparison.rst", category="5.5 Virtual RTSA"),
        summary=report(
            SURG.COMPARISON_SUMMARY, caption="../report/surgery_comparison_summary.rst", category="5.5 Virtual RTSA"
        ),
    log:
        "logs/surgery/comparison.log",
    benchmark:
        "benchmarks/surgery/comparison.tsv"
    localrule: True
    threads: 1
    resources:
        mem_mb=RES.MEM_SMALL_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    params:
        **SURG.grid_angles(config),
        motions=SURG_MSK_CFG["trials"],
    script:
        "../scripts/surgery_comparison.py"


rule surgery_published_comparison:
    """The thesis's published findings of 5.5-5.6 and its conclusions beside the regenerated values."""
    input:
        **SURG.published_inputs(config),
    output:
        report(SURG.PUBLISHED, caption="../report/surgery_published_comparison.rst", category="5.5 Virtual RTSA"),
    log:
        "logs/surgery/published_comparison.log",
    benchmark:
        "benchmarks/surgery/published_comparison.tsv"
    localrule: True
    threads: 1
    resources:
        mem_mb=RES.MEM_SMALL_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    params:
        published=SURG_MSK_CFG["published"],
        body_mass_kg=SURG_MSK_CFG["body_mass_kg"],
    script:
        "../scripts/surgery_published_comparison.py"


register(outputs=SURG.all_outputs(config))
