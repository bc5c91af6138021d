# Stage 3: verification of the geometry method by virtual surgery (thesis 4.2.11, Tab. 2) and its
# sensitivity analysis (thesis 4.2.12, Tab. 3-7, Fig. 51-55); see docs/verification.md.
# Both run the geometry stage's library (rtsa.geometry) exactly as the geometry rules do (the one
# GEOMETRY_RUN of common.smk) on a seeded draw of the included shoulders of the checked geometry
# sheet: one job per shoulder (virtual surgery) and a few per drawn shoulder for the sensitivity
# analyses (sensitivity_cells_<k>), so that Snakemake runs them in parallel.
from rtsa.verification import sheet_files

VER = verification_targets
SENS_CFG = config["sensitivity"]


wildcard_constraints:
    analysis="|".join(verification_targets.ANALYSES),


checkpoint verification_selection:
    input:
        sheet=VER.GEOMETRY_SHEET,
    output:
        VER.VER_SELECTION,
    log:
        "logs/verification/selection.log",
    benchmark:
        "benchmarks/verification/selection.tsv"
    localrule: True
    threads: 1
    resources:
        mem_mb=RES.MEM_MEDIUM_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    params:
        n=config["verification"]["n_shoulders"],
        seed=config["verification"]["seed"],
    script:
        "../scripts/verification_select.py"


# a second checkpoint (`use rule` of a checkpoint does not make a checkpoint)
checkpoint sensitivity_selection:
    input:
        sheet=VER.GEOMETRY_SHEET,
    output:
        VER.SENS_SELECTION,
    log:
        "logs/sensitivity/selection.log",
    benchmark:
        "benchmarks/sensitivity/selection.tsv"
    localrule: True
    threads: 1
    resources:
        mem_mb=RES.MEM_MEDIUM_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    params:
        n=SENS_CFG["n_shoulders"],
        seed=SENS_CFG["seed"],
    script:
        "../scripts/verification_select.py"


rule verification_shoulder:
    input:
        sheet=VER.GEOMETRY_SHEET,
        selection=VER.VER_SELECTION,
        statistics=GEOMETRY_RUN.statistics_inputs,
        # the shoulder's raw files, so that a changed file re-runs it
        files=lambda w: sheet_files(checkpoints.geometry_sheet.get().output[0], w.shoulder),
    output:
        VER.VER_SHOULDER,
    log:
        "logs/verification/shoulders/{shoulder}.log",
    benchmark:
        "benchmarks/verification/shoulders/{shoulder}.tsv"
    threads: 1
    resources:
        mem_mb=RES.geometry_mem(RES.sheet_ct),
        runtime=RES.geometry_runtime(RES.sheet_ct, RES.VERIFICATION_SHOULDER_S),
    params:
        **GEOMETRY_RUN.params(),
        cut=VER.virtual_cut(config),
    script:
        "../scripts/verification_shoulder.py"


rule verification_table:
    input:
        shoulders=lambda w: expand(VER.VER_SHOULDER, shoulder=drawn(checkpoints.verification_selection)),
    output:
        report(
            VER.VIRTUAL_SURGERY,
            caption="../report/verification_virtual_surgery.rst",
            category="4.2 Verification and sensitivity",
        ),
    log:
        "logs/verification/virtual_surgery.log",
    benchmark:
        "benchmarks/verification/virtual_surgery.tsv"
    localrule: True
    threads: 1
    resources:
        mem_mb=RES.MEM_SMALL_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    script:
        "../scripts/verification_table.py"


# Each drawn shoulder's analyses run in RES.SENSITIVITY_JOBS_PER_SHOULDER jobs, the analyses spread
# so that the jobs take about the same time (rtsa.resources.sensitivity_parts): the slowest
# shoulder's cells (121 s of CPU in one job) no longer hold up the tables, figures and document at
# the end of the run. Within a job the CT surface, the radiographs, the default fit and the humerus
# scans and clavicle fit the cells share are made once (rtsa.verification.sensitivity.shoulder_job);
# a cell is the same whichever job computes it (the scan cache returns copies of results from
# byte-identical inputs). One cells file per analysis.
for _k, _part in enumerate(
    RES.sensitivity_parts(VER.analyses(config), SENS_CFG["grids"], RES.SENSITIVITY_JOBS_PER_SHOULDER), start=1
):

    rule:
        name:
            f"sensitivity_cells_{_k}"
        input:
            sheet=VER.GEOMETRY_SHEET,
            selection=VER.SENS_SELECTION,
            statistics=GEOMETRY_RUN.statistics_inputs,
            default=VER.GEOMETRY_SHOULDER,
        output:
            expand(VER.SENS_CELLS, analysis=_part, allow_missing=True),
        log:
            f"logs/sensitivity/cells/{{shoulder}}.{_k}.log",
        benchmark:
            f"benchmarks/sensitivity/cells/{{shoulder}}.{_k}.tsv"
        priority: RES.PRIORITY_LONG_JOBS
        threads: 1
        resources:
            mem_mb=RES.geometry_mem(RES.sheet_ct),
            runtime=RES.sensitivity_cells_runtime(_part, SENS_CFG["grids"]),
        params:
            **GEOMETRY_RUN.params(),
            analyses=_part,
            grids=VER.cells_grids(config, _part),
            cache=SENS_CFG["cache_scans"],
        script:
            "../scripts/sensitivity_cells.py"


# an analysis that is not among sensitivity.analyses (e.g. the on-demand `resection`), asked for by
# its table: one job per shoulder for that analysis alone
if VER.on_demand_analyses(config):

    use rule sensitivity_cells_1 as sensitivity_cells_on_demand with:
        output:
            VER.SENS_CELLS,
        log:
            "logs/sensitivity/cells/{analysis}/{shoulder}.log",
        benchmark:
            "benchmarks/sensitivity/cells/{analysis}/{shoulder}.tsv"
        wildcard_constraints:
            analysis="|".join(VER.on_demand_analyses(config)),
        resources:
            mem_mb=RES.geometry_mem(RES.sheet_ct),
            runtime=RES.sensitivity_cells_runtime(None, SENS_CFG["grids"]),
        params:
            **GEOMETRY_RUN.params(),
            analyses=lambda wc: [wc.analysis],
            grids=lambda wc: VER.cells_grids(config, [wc.analysis]),
            cache=SENS_CFG["cache_scans"],


rule sensitivity_table:
    input:
        cells=lambda w: expand(VER.SENS_CELLS, analysis=w.analysis, shoulder=drawn(checkpoints.sensitivity_selection)),
        selection=VER.SENS_SELECTION,
    output:
        long=report(
            VER.SENS_LONG, caption="../report/sensitivity_table.rst", category="4.2 Verification and sensitivity"
        ),
        printed=VER.SENS_TABLE,
    log:
        "logs/sensitivity/{analysis}.log",
    benchmark:
        "benchmarks/sensitivity/{analysis}.tsv"
    localrule: True
    threads: 1
    resources:
        mem_mb=RES.MEM_SMALL_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    params:
        values=lambda w: SENS_CFG["grids"][w.analysis],
    script:
        "../scripts/sensitivity_table.py"


# On demand (not in `all`): the first drawn shoulder's analyses VER.CACHE_CHECK_ANALYSES re-run
# without the scan cache and the shared contour fits, and compared with the cached cells at the
# file's precision.
rule sensitivity_cache_check:
    input:
        sheet=VER.GEOMETRY_SHEET,
        selection=VER.SENS_SELECTION,
        statistics=GEOMETRY_RUN.statistics_inputs,
        defaults=lambda w: expand(VER.GEOMETRY_SHOULDER, shoulder=drawn(checkpoints.sensitivity_selection)[:1]),
        cells=lambda w: expand(
            VER.SENS_CELLS, analysis=VER.CACHE_CHECK_ANALYSES, shoulder=drawn(checkpoints.sensitivity_selection)[:1]
        ),
    output:
        VER.CACHE_CHECK,
    log:
        "logs/sensitivity/cache_check.log",
    benchmark:
        "benchmarks/sensitivity/cache_check.tsv"
    threads: 1
    resources:
        mem_mb=RES.geometry_mem(RES.largest_sheet_ct),
        runtime=RES.geometry_runtime(RES.largest_sheet_ct, RES.SENSITIVITY_CACHE_CHECK_S),
    params:
        **GEOMETRY_RUN.params(),
        analyses=VER.CACHE_CHECK_ANALYSES,
        grids=SENS_CFG["grids"],
    script:
        "../scripts/sensitivity_cache_check.py"


# beyond the thesis, demo only (a validation: it reads the demo's ground truth): the COR and
# prolongation errors against the films' centring difference (rtsa.verification.centring,
# docs/verification.md "Centring"). On demand (target `centring`, in the Snakefile): each
# shoulder's job regenerates its films 1 + len(grid) times and runs the method on each (the
# point-source versions also with the parallax correction, rtsa.geometry.parallax: one refit).
# The jobs run the demo generator (workflow/scripts/centring_shoulder.py): its bones are inputs.
from rtsa.demo import targets as demo_targets


rule centring_shoulder:
    input:
        selection=VER.SENS_SELECTION,
        truth=data_source.DEMO_GEOMETRY_TRUTH,  # the demo cohort (its shoulders are regenerated)
        statistics=GEOMETRY_RUN.statistics_inputs,
        bones=lambda wc: demo_targets.geometry_bones(config),
    output:
        VER.CENTRING_SHOULDER,
    log:
        "logs/sensitivity/centring/{shoulder}.log",
    benchmark:
        "benchmarks/sensitivity/centring/{shoulder}.tsv"
    threads: 1
    resources:
        mem_mb=RES.MEM_XLARGE_MB,
        runtime=RES.centring_shoulder_runtime_min(len(SENS_CFG["grids"]["centring"])),
    params:
        **GEOMETRY_RUN.params(),
        demo=config["demo"]["geometry"],
        seed=config["demo"]["seed"],
        grid=SENS_CFG["grids"]["centring"],
        direction=SENS_CFG["centring_direction"],
        model_dir=config["data"]["msk"]["model_dir"],
        model_file=config["data"]["msk"]["model_file"],
    script:
        "../scripts/centring_shoulder.py"


rule centring_table:
    input:
        shoulders=lambda w: expand(VER.CENTRING_SHOULDER, shoulder=drawn(checkpoints.sensitivity_selection)),
    output:
        long=report(
            VER.CENTRING_LONG,
            caption="../report/sensitivity_centring.rst",
            category="4.2 Verification and sensitivity",
        ),
        table=VER.CENTRING_TABLE,
    log:
        "logs/sensitivity/centring_table.log",
    benchmark:
        "benchmarks/sensitivity/centring_table.tsv"
    localrule: True
    threads: 1
    resources:
        mem_mb=RES.MEM_SMALL_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    script:
        "../scripts/centring_table.py"


# a study without geometry data (and no data.geometry.demo) leaves the stage out (rtsa.source)
if data_source.stage_runs(config, "verification"):
    register(outputs=VER.all_outputs(config))
