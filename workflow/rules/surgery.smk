# Stage 6: virtual RTSA and the safe zone of humerus prolongation (thesis 4.6, 5.5-5.6).
# See docs/surgery.md. Model states are edit lists of rtsa.surgery.edits, written with their
# parameters (and the source of the RTSA numbers) to results/surgery/states.tsv; geometry and
# joint load come from the msk stage's library (export_state_trial, solve_load).
from rtsa.surgery import targets as surgery_lib

SURG = surgery_lib.SURGERY
SURG_CFG = config["surgery"]
SURG_MODEL = SURG_CFG["model"]
SURG_SZ = SURG_CFG["safe_zone"]
SURG_GRID_T = list(SURG_SZ["trials"].values())
SURG_PROL, SURG_LAT = surgery_lib.grid_spec(SURG_CFG)
SURG_PROL_NAMES = [surgery_lib.fmt(p) for p in SURG_PROL]
SURG_LAT_NAMES = [surgery_lib.fmt(v) for v in SURG_LAT]
SURG_STATES_TSV = f"{SURG}/states.tsv"
SURG_FULL = surgery_lib.full_states(config)
SURG_GRID = f"{SURG}/grid/geometry"
SURG_GRID_FILES = list(map(msk_trial_file, SURG_GRID_T))
SURG_GRID_AXES = dict(zip(SURG_GRID_T, map(msk_x_axis, SURG_GRID_T)))
SURG_FIGS = surgery_lib.figure_specs(config)

_surg_problems = surgery_lib.config_problems(config) if msk_enabled() else []
if _surg_problems:
    raise WorkflowError("surgery stage: " + "\n".join(_surg_problems))

# The cohort statistics are an input when the config asks for them and they can exist (the file
# is there, or a rule makes it from a results/geometry/cohort.tsv that exists or is made).
_SURG_PAR = SURG_CFG["parameters"]
_SURG_COHORT_IN = globals().get("COHORT_IN", "results/geometry/cohort.tsv")
SURG_STATISTICS = (
    []
    if _SURG_PAR["source"] == "fixed"
    else [_SURG_PAR["statistics"]]
    if _SURG_PAR["source"] == "cohort"
    or Path(_SURG_PAR["statistics"]).exists()
    or (
        any(r.is_producer(_SURG_PAR["statistics"]) for r in workflow.rules)
        and (Path(_SURG_COHORT_IN).exists() or any(r.is_producer(_SURG_COHORT_IN) for r in workflow.rules))
    )
    else []
)


wildcard_constraints:
    sstate="|".join(SURG_FULL),
    prol="|".join(p.replace(".", r"\.") for p in SURG_PROL_NAMES),


rule surgery_states:
    """Every model state of the stage with its edits and the source of the RTSA numbers."""
    input:
        statistics=SURG_STATISTICS,
    output:
        report(SURG_STATES_TSV, caption="../report/surgery_states.rst", category="5.5 Virtual RTSA"),
    params:
        cfg=surgery_lib.state_config(config),
    log:
        "logs/surgery/states.log",
    benchmark:
        "benchmarks/surgery/states.tsv"
    script:
        "../scripts/surgery_states.py"


rule surgery_geometry:
    """Muscle geometry of a full trial on an RTSA-related model state (no_rc, rtsa, Fig. 107)."""
    input:
        model=MSK_MODEL,
        trial=lambda w: msk_trial_file(w.trial),
        states=SURG_STATES_TSV,
    output:
        f"{SURG}/geometry/{{sstate}}/{{trial}}.parquet",
    wildcard_constraints:
        trial="|".join(MSK_TRIALS),
    params:
        x_axis=lambda w: msk_x_axis(w.trial),
        step=lambda w: MSK_CFG["step"][msk_x_axis(w.trial)],
        max_frames=MSK_CFG["max_frames"],
        arm_bodies=MSK_CFG["arm_bodies"],
    log:
        "logs/surgery/geometry/{sstate}/{trial}.log",
    benchmark:
        "benchmarks/surgery/geometry/{sstate}/{trial}.tsv"
    script:
        "../scripts/surgery_geometry.py"


rule surgery_load:
    """Active and passive GH load of one RTSA-related state, trial and muscle model."""
    input:
        geometry=f"{SURG}/geometry/{{sstate}}/{{trial}}.parquet",
        muscles=f"{MSK}/tab09_muscles.tsv",
        segments=f"{MSK}/tab10_segments.tsv",
    output:
        active=f"{SURG}/load/{{sstate}}/{{model}}/{{trial}}_active.tsv",
        passive=f"{SURG}/load/{{sstate}}/{{model}}/{{trial}}_passive.tsv",
    wildcard_constraints:
        trial="|".join(MSK_TRIALS),
        model="haeufle|thelen|mclean|geyer",
    params:
        constants=MSK_CFG["muscle_models"],
        solver=MSK_CFG["solver"],
        equilibrium_coordinates=MSK_CFG["equilibrium_coordinates"],
        arm_bodies=MSK_CFG["arm_bodies"],
    log:
        "logs/surgery/load/{sstate}/{model}/{trial}.log",
    benchmark:
        "benchmarks/surgery/load/{sstate}/{model}/{trial}.tsv"
    script:
        "../scripts/surgery_load.py"


# --------------------------------------------------------------------------- safe-zone grid
rule surgery_grid_geometry:
    """Geometry of one row of the grid (one prolongation, every lateralisation) at the angles only."""
    input:
        model=MSK_MODEL,
        trials=SURG_GRID_FILES,
        states=SURG_STATES_TSV,
    output:
        expand(f"{SURG_GRID}/p{{{{prol}}}}/l{{lat}}/{{trial}}.parquet", lat=SURG_LAT_NAMES, trial=SURG_GRID_T),
    params:
        jobs=lambda w: surgery_lib.grid_row_jobs(config, w.prol),
        x_axis=SURG_GRID_AXES,
        angles=SURG_SZ["angles_deg"],
        tolerance=SURG_SZ["angle_tolerance_deg"],
        arm_bodies=MSK_CFG["arm_bodies"],
    log:
        "logs/surgery/grid/p{prol}.log",
    benchmark:
        "benchmarks/surgery/grid/p{prol}.tsv"
    script:
        "../scripts/surgery_grid_geometry.py"


rule surgery_grid_reference:
    """The anatomical model (all muscles) at the grid's frames: the safe-zone boundary."""
    input:
        model=MSK_MODEL,
        trials=SURG_GRID_FILES,
        states=SURG_STATES_TSV,
    output:
        expand(f"{SURG_GRID}/reference/{{trial}}.parquet", trial=SURG_GRID_T),
    params:
        jobs=[("grid_reference", t) for t in SURG_GRID_T],
        x_axis=SURG_GRID_AXES,
        angles=SURG_SZ["angles_deg"],
        tolerance=SURG_SZ["angle_tolerance_deg"],
        arm_bodies=MSK_CFG["arm_bodies"],
    log:
        "logs/surgery/grid/reference.log",
    benchmark:
        "benchmarks/surgery/grid/reference.tsv"
    script:
        "../scripts/surgery_grid_geometry.py"


rule surgery_grid_load:
    """Active and passive GH load of every grid state and of the reference at the angles, one trial."""
    input:
        geometry=[f"{SURG_GRID}/reference/{{gtrial}}.parquet"]
        + expand(f"{SURG_GRID}/p{{prol}}/l{{lat}}/{{{{gtrial}}}}.parquet", prol=SURG_PROL_NAMES, lat=SURG_LAT_NAMES),
        states=SURG_STATES_TSV,
        muscles=f"{MSK}/tab09_muscles.tsv",
        segments=f"{MSK}/tab10_segments.tsv",
    output:
        f"{SURG}/grid/load_{{gtrial}}.tsv",
    wildcard_constraints:
        gtrial="|".join(SURG_GRID_T),
    params:
        model=SURG_MODEL,
        motions=MSK_CFG["trials"],
        constants=MSK_CFG["muscle_models"],
        solver=MSK_CFG["solver"],
        equilibrium_coordinates=MSK_CFG["equilibrium_coordinates"],
        arm_bodies=MSK_CFG["arm_bodies"],
    log:
        "logs/surgery/grid_load_{gtrial}.log",
    benchmark:
        "benchmarks/surgery/grid_load_{gtrial}.tsv"
    script:
        "../scripts/surgery_grid_load.py"


rule surgery_safe_zone:
    """The grid table of all trials, and the largest prolongation below the anatomical load per
    motion, angle and mode."""
    input:
        loads=expand(f"{SURG}/grid/load_{{gtrial}}.tsv", gtrial=SURG_GRID_T),
    output:
        grid=report(f"{SURG}/grid_load.tsv", caption="../report/surgery_grid_load.rst", category="5.6 Safe zone"),
        safe_zone=report(f"{SURG}/safe_zone.tsv", caption="../report/surgery_safe_zone.rst", category="5.6 Safe zone"),
    log:
        "logs/surgery/safe_zone.log",
    benchmark:
        "benchmarks/surgery/safe_zone.tsv"
    script:
        "../scripts/surgery_safe_zone.py"


# --------------------------------------------------------------------------- comparisons
rule surgery_comparison:
    """Before (anatomical) against after (no_rc, rtsa) per motion and mode, and a summary."""
    input:
        anatomical=surgery_lib.comparison_loads(config, "anatomical"),
        no_rc=surgery_lib.comparison_loads(config, "no_rc"),
        rtsa=surgery_lib.comparison_loads(config, "rtsa"),
    output:
        no_rc=report(f"{SURG}/comparison_no_rc.tsv", caption="../report/surgery_comparison.rst",
                     category="5.5 Virtual RTSA"),
        rtsa=report(f"{SURG}/comparison_rtsa.tsv", caption="../report/surgery_comparison.rst",
                    category="5.5 Virtual RTSA"),
        summary=report(f"{SURG}/comparison_summary.tsv", caption="../report/surgery_comparison_summary.rst",
                       category="5.5 Virtual RTSA"),
    params:
        motions=MSK_CFG["trials"],
        angles=SURG_SZ["angles_deg"],
        tolerance=SURG_SZ["angle_tolerance_deg"],
    log:
        "logs/surgery/comparison.log",
    benchmark:
        "benchmarks/surgery/comparison.tsv"
    script:
        "../scripts/surgery_comparison.py"


# --------------------------------------------------------------------------- figures
for _fig, (_stem, _kind, _motion, _extra) in SURG_FIGS.items():

    rule:
        name:
            f"{_fig}_surgery"
        input:
            **surgery_lib.figure_inputs(config, _kind, _motion, _extra),
        output:
            report(fig(_stem), caption=f"../report/{_fig}.rst",
                   category="5.6 Safe zone" if _kind in ("safe_zone", "fig107") else "5.5 Virtual RTSA"),
        params:
            figure=_fig,
            kind=_kind,
            motion=_motion,
            extra=_extra,
            x_axis=MSK_CFG["x_axis"][_motion],
            levels=SURG_SZ.get("contour_levels", 12),
            style=config["figures"],
        log:
            f"logs/figures/{_fig}.log",
        benchmark:
            f"benchmarks/figures/{_fig}.tsv"
        script:
            "../scripts/surgery_figure.py"


if msk_enabled():
  register(
    outputs=[SURG_STATES_TSV, f"{SURG}/grid_load.tsv", f"{SURG}/safe_zone.tsv", f"{SURG}/comparison_no_rc.tsv",
             f"{SURG}/comparison_rtsa.tsv", f"{SURG}/comparison_summary.tsv"],
    figures=[s for s, _, _, _ in SURG_FIGS.values()],
  )
