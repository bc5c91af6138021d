# Stage 5: muscle paths ("muscle geometry") from the OpenSim shoulder model, four Hill-type muscle models,
# quasi-static muscle redundancy and glenohumeral joint load (thesis 4.3-4.5, 5.3-5.4).
# See docs/msk.md. The model and trials are third-party data read from data.msk.model_dir.
MSK = msk_targets
MSK_CFG = config["msk"]
MSK_TRIALS = list(MSK_CFG["trials"])
MSK_SOLVER = MSK.solver_params(config)  # how every joint-load job solves
# MSK_LOAD_MODELS (common.smk): the models each msk_load job solves; msk_model (common.smk): the
# model file as an input function that explains missing OpenSim data


rule msk_geometry:
    """Per trial and model state: lengths, J^T f moment arms, arm force directions, gravity."""
    input:
        model=msk_model,
        trials=lambda w: [MSK.trial_file(config, w.trial)],
    output:
        MSK.GEOMETRY,
    log:
        "logs/msk/geometry/{state}/{trial}.log",
    benchmark:
        "benchmarks/msk/geometry/{state}/{trial}.tsv"
    wildcard_constraints:
        state="|".join(MSK_CFG["states"]),
        trial="|".join(MSK_TRIALS),
    group:
        RES.GROUP_MSK
    threads: 1
    resources:
        mem_mb=RES.MEM_MEDIUM_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    params:
        jobs=lambda w: [(w.state, w.trial)],  # the script exports a list of (state, trial)
        edits=lambda w: {w.state: MSK_CFG["states"][w.state]},
        x_axis=lambda w: MSK.geometry_params(config, [w.trial])["x_axis"],
        step=lambda w: MSK.geometry_params(config, [w.trial])["step"],
        max_frames=MSK_CFG["max_frames"],
        arm_bodies=MSK_CFG["arm_bodies"],
        coordinate_margin_deg=config["plausibility"]["coordinate_margin_deg"],
    script:
        "../scripts/msk_geometry.py"


rule msk_parameters:
    """Tab. 9 and Tab. 10 as used by the solver (table or model values, per config)."""
    input:
        model=msk_model,
        muscles=MSK_CFG["muscle_table"],
        segments=MSK_CFG["segment_table"],
    output:
        muscles=report(MSK.TAB09, caption="../report/msk_tab09.rst", category="4.3 Musculoskeletal model"),
        segments=report(MSK.TAB10, caption="../report/msk_tab10.rst", category="4.3 Musculoskeletal model"),
    log:
        "logs/msk/parameters.log",
    benchmark:
        "benchmarks/msk/parameters.tsv"
    localrule: True
    threads: 1
    resources:
        mem_mb=RES.MEM_MEDIUM_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    params:
        muscle_source=MSK_CFG["muscle_parameters"],
        mass_source=MSK_CFG["segment_masses"],
    script:
        "../scripts/msk_parameters.py"


rule msk_motions:
    """Tab. 8: the studied motions and the range of the exported frames."""
    input:
        expand(MSK.GEOMETRY, state="anatomical", trial=MSK_TRIALS),
    output:
        report(MSK.TAB08, caption="../report/msk_tab08.rst", category="4.3 Musculoskeletal model"),
    log:
        "logs/msk/motions.log",
    benchmark:
        "benchmarks/msk/motions.tsv"
    localrule: True
    threads: 1
    resources:
        mem_mb=RES.MEM_MEDIUM_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    params:
        trials=MSK_CFG["trials"],
    script:
        "../scripts/msk_motions.py"


rule msk_curves:
    """Force-length relations of CE, PEE, total and SEE of one muscle for every model."""
    input:
        muscles=MSK.TAB09,
    output:
        MSK.CURVES,
    log:
        "logs/msk/curves.log",
    benchmark:
        "benchmarks/msk/curves.tsv"
    localrule: True
    threads: 1
    resources:
        mem_mb=RES.MEM_SMALL_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    params:
        models=list(MSK.CURVE_MODELS),  # Fig. 64-68 show all four, whatever msk.models runs
        constants=MSK_CFG["muscle_models"],
        curves=MSK_CFG["curves"],
    script:
        "../scripts/msk_curves.py"


rule msk_load:
    """Active and passive GH joint load of one trial and state, every muscle model in one job (the
    solver is ~0.3 s per model and trial, the job's start-up ~1 s; docs/performance.md)."""
    input:
        geometry=[MSK.GEOMETRY],
        muscles=MSK.TAB09,
        segments=MSK.TAB10,
    output:
        MSK.job_load_tables(MSK.LOAD, [("{state}", "{trial}")], MSK_LOAD_MODELS),
    log:
        "logs/msk/load/{state}/{trial}.log",
    benchmark:
        "benchmarks/msk/load/{state}/{trial}.tsv"
    wildcard_constraints:
        state="|".join(MSK_CFG["states"]),
        trial="|".join(MSK_TRIALS),
    group:
        RES.GROUP_MSK
    threads: 1
    resources:
        mem_mb=RES.MEM_MEDIUM_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    params:
        **MSK_SOLVER,
        jobs=lambda w: [(w.state, w.trial)],
        models=MSK_LOAD_MODELS,
        tables=lambda w: MSK.LOAD,  # a pattern the script fills in (a function: not expanded here)
    script:
        "../scripts/msk_load.py"


rule msk_load_summary:
    """Frames, convergence, residual and peak load of every load table."""
    input:
        MSK.load_tables(config),
    output:
        report(MSK.SUMMARY, caption="../report/msk_load_summary.rst", category="5.3 Joint load"),
    log:
        "logs/msk/load_summary.log",
    benchmark:
        "benchmarks/msk/load_summary.tsv"
    localrule: True
    threads: 1
    resources:
        mem_mb=RES.MEM_SMALL_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    params:
        body_mass_kg=MSK_CFG["body_mass_kg"],
    script:
        "../scripts/msk_summary.py"


rule msk_published_comparison:
    """The thesis's published findings of 5.3-5.4 beside the regenerated values."""
    input:
        MSK.published_inputs(config),
    output:
        report(MSK.PUBLISHED, caption="../report/msk_published_comparison.rst", category="5.3 Joint load"),
    log:
        "logs/msk/published_comparison.log",
    benchmark:
        "benchmarks/msk/published_comparison.tsv"
    localrule: True
    threads: 1
    resources:
        mem_mb=RES.MEM_SMALL_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    params:
        published=MSK_CFG["published"],
        body_mass_kg=MSK_CFG["body_mass_kg"],
        figure_trial=MSK_CFG["figure_trial"],
        trials=MSK_CFG["trials"],
        x_axis=MSK_CFG["x_axis"],
        reference_model=MSK_CFG["reference_model"],
        tolerance=MSK_CFG["published"]["angle_tolerance_deg"],
    script:
        "../scripts/msk_published_comparison.py"


rule msk_variants:
    """The three largest disagreements with the thesis solved again, the reference model active,
    one setting changed at a time (msk.variants; ~2.5 s of solver per variant)."""
    input:
        model=msk_model,
        geometry=expand(MSK.GEOMETRY, state="anatomical", trial=MSK.variant_trials(config)),
        rtsa=[MSK_VARIANT_PAIR["geometry"]] if MSK_VARIANT_PAIR else [],
        muscles=MSK_CFG["muscle_table"],
        segments=MSK.TAB10,
    output:
        report(MSK.VARIANTS, caption="../report/msk_variants.rst", category="5.3 Joint load"),
    log:
        "logs/msk/variants.log",
    benchmark:
        "benchmarks/msk/variants.tsv"
    threads: 1
    resources:
        mem_mb=RES.MEM_MEDIUM_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    params:
        msk=MSK.variant_params(config),
        pair=[MSK_VARIANT_PAIR["state"], MSK_VARIANT_PAIR["trial"]] if MSK_VARIANT_PAIR else [],
    script:
        "../scripts/msk_variants.py"


register(outputs=MSK.all_outputs(config), raw=MSK.all_raw_inputs(config))


# --------------------------------------------------------------------------- on demand
rule msk_feasibility:
    """Which msk.muscle_parameters setting lets each muscle model carry every active frame
    without reserve actuators (not part of `all`)."""
    input:
        model=MSK.model_file(config),
        geometry=expand(MSK.GEOMETRY, state="anatomical", trial=MSK_TRIALS),
        muscles=MSK_CFG["muscle_table"],
        segments=MSK.TAB10,
    output:
        report(MSK.FEASIBILITY, caption="../report/msk_feasibility.rst", category="5.3 Joint load"),
    log:
        "logs/msk/feasibility.log",
    benchmark:
        "benchmarks/msk/feasibility.tsv"
    threads: 1
    resources:
        mem_mb=RES.MEM_MEDIUM_MB,
        runtime=RES.RUNTIME_FEASIBILITY_MIN,
    params:
        **MSK_SOLVER,
        models=MSK_CFG["models"],
    script:
        "../scripts/msk_feasibility.py"


# --------------------------------------------------------------------------- the peer (on demand)
MSK_OSIM = MSK_CFG["opensim_comparison"]


rule msk_opensim_comparison:
    """OpenSim StaticOptimization + JointReaction against our solver (not part of `all`)."""
    input:
        model=msk_model,
        geometry=expand(MSK.GEOMETRY, state="anatomical", trial=MSK_OSIM["trials"]),
        muscles=MSK_CFG["muscle_table"],
        segments=MSK_CFG["segment_table"],
    output:
        summary=report(
            MSK.OPENSIM_COMPARISON, caption="../report/msk_opensim_comparison.rst", category="5.3 Joint load"
        ),
        frames=expand(MSK.OPENSIM_FRAMES, trial=MSK_OSIM["trials"]),
    log:
        "logs/msk/opensim_comparison.log",
    benchmark:
        "benchmarks/msk/opensim_comparison.tsv"
    threads: 1
    resources:
        mem_mb=RES.MEM_XLARGE_MB,
        runtime=RES.RUNTIME_OPENSIM_MIN,
    params:
        **MSK_SOLVER,
        trials=MSK_OSIM["trials"],
        model_name=MSK_OSIM["model"],
        convergence=MSK_OSIM["convergence_tolerance"],
        max_frames=MSK_OSIM["max_frames"],
        workdir=MSK.OPENSIM_WORK,
    script:
        "../scripts/msk_opensim_comparison.py"
