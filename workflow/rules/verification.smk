# Stage 3: verification of the geometry method by virtual surgery (thesis 4.2.11, Tab. 2) and its
# sensitivity analysis (thesis 4.2.12, Tab. 3-7, Fig. 51-55); see docs/verification.md.
# Both run the geometry stage's library (rtsa.geometry) with config[geometry] on a seeded draw of
# the included shoulders of the geometry sheet: one job per shoulder (virtual surgery) and one
# per shoulder x analysis (sensitivity), so that Snakemake runs them in parallel.
from rtsa.verification.selection import drawn_ids, sheet_files

VER = "results/verification"
SENS = "results/sensitivity"
SENS_ANALYSES = ["rotation", "magnification", "ratio", "sphere_area", "nodes"]
SENS_FIGURES = {
    "rotation": ("fig51", "fig51_sensitivity_rotation"),
    "magnification": ("fig52", "fig52_sensitivity_magnification"),
    "ratio": ("fig53", "fig53_sensitivity_ratio"),
    "sphere_area": ("fig54", "fig54_sensitivity_sphere_area"),
    "nodes": ("fig55", "fig55_sensitivity_nodes"),
}
# The geometry stage's checked sheet (file columns relative to the working directory) and how its
# rule runs a shoulder: the same settings, CT threshold and DICOM spacing arguments.
GEOMETRY_DIR = "results/geometry"
GEOMETRY_SHEET = f"{GEOMETRY_DIR}/shoulders.tsv"
GEOMETRY_CFG = config.get("geometry", {})
GEOMETRY_RUN = {
    "cfg": GEOMETRY_CFG,
    "threshold_hu": GEOMETRY_CFG.get("bone_threshold_hu", 400.0),
    "radiograph_kw": {k: config["magnification"][k] for k in ("spacing_tag", "spacing_fallback", "device_correction")},
    "root": ".",
}
# an empty geometry.magnification_range_pct means: the magnification study's observed range
GEOMETRY_STATISTICS = [] if GEOMETRY_CFG.get("magnification_range_pct") else ["results/magnification/statistics.tsv"]


wildcard_constraints:
    analysis="|".join(SENS_ANALYSES),


checkpoint verification_selection:
    input:
        sheet=GEOMETRY_SHEET,
    output:
        f"{VER}/selection.tsv",
    params:
        n=config["verification"]["n_shoulders"],
        seed=config["verification"]["seed"],
    log:
        "logs/verification/selection.log",
    benchmark:
        "benchmarks/verification/selection.tsv"
    script:
        "../scripts/verification_select.py"


rule verification_shoulder:
    input:
        sheet=GEOMETRY_SHEET,
        selection=f"{VER}/selection.tsv",
        statistics=GEOMETRY_STATISTICS,
        # the shoulder's raw files, so that a changed file re-runs it
        files=lambda w: sheet_files(checkpoints.geometry_sheet.get().output[0], w.shoulder),
    output:
        f"{VER}/shoulders/{{shoulder}}.json",
    params:
        run=GEOMETRY_RUN,
    log:
        "logs/verification/shoulders/{shoulder}.log",
    benchmark:
        "benchmarks/verification/shoulders/{shoulder}.tsv"
    script:
        "../scripts/verification_shoulder.py"


rule verification_table:
    input:
        shoulders=lambda w: expand(
            f"{VER}/shoulders/{{shoulder}}.json",
            shoulder=drawn_ids(checkpoints.verification_selection.get().output[0]),
        ),
    output:
        report(f"{VER}/virtual_surgery.tsv", caption="../report/verification_virtual_surgery.rst",
               category="4.2 Verification and sensitivity"),
    log:
        "logs/verification/virtual_surgery.log",
    benchmark:
        "benchmarks/verification/virtual_surgery.tsv"
    script:
        "../scripts/verification_table.py"


checkpoint sensitivity_selection:
    input:
        sheet=GEOMETRY_SHEET,
    output:
        f"{SENS}/selection.tsv",
    params:
        n=config["sensitivity"]["n_shoulders"],
        seed=config["sensitivity"]["seed"],
    log:
        "logs/sensitivity/selection.log",
    benchmark:
        "benchmarks/sensitivity/selection.tsv"
    script:
        "../scripts/verification_select.py"


rule sensitivity_cells:
    input:
        sheet=GEOMETRY_SHEET,
        selection=f"{SENS}/selection.tsv",
        statistics=GEOMETRY_STATISTICS,
        default=f"{GEOMETRY_DIR}/{{shoulder}}/geometry.json",
    output:
        f"{SENS}/cells/{{analysis}}/{{shoulder}}.tsv",
    params:
        values=lambda w: config["sensitivity"]["grids"][w.analysis],
        run=GEOMETRY_RUN,
        cache=config["sensitivity"].get("cache_scans", True),
    log:
        "logs/sensitivity/cells/{analysis}/{shoulder}.log",
    benchmark:
        "benchmarks/sensitivity/cells/{analysis}/{shoulder}.tsv"
    script:
        "../scripts/sensitivity_cells.py"


rule sensitivity_table:
    input:
        cells=lambda w: expand(
            f"{SENS}/cells/{w.analysis}/{{shoulder}}.tsv",
            shoulder=drawn_ids(checkpoints.sensitivity_selection.get().output[0]),
        ),
        selection=f"{SENS}/selection.tsv",
    output:
        long=report(f"{SENS}/{{analysis}}.tsv", caption="../report/sensitivity_table.rst",
                    category="4.2 Verification and sensitivity"),
        printed=f"{SENS}/{{analysis}}_table.tsv",
    params:
        values=lambda w: config["sensitivity"]["grids"][w.analysis],
    log:
        "logs/sensitivity/{analysis}.log",
    benchmark:
        "benchmarks/sensitivity/{analysis}.tsv"
    script:
        "../scripts/sensitivity_table.py"


# On demand (not in `all`): the first drawn shoulder's analyses re-run without the scan cache and
# compared with the cached cells at the file's precision.
rule sensitivity_cache_check:
    input:
        sheet=GEOMETRY_SHEET,
        selection=f"{SENS}/selection.tsv",
        statistics=GEOMETRY_STATISTICS,
        defaults=lambda w: expand(
            f"{GEOMETRY_DIR}/{{shoulder}}/geometry.json",
            shoulder=drawn_ids(checkpoints.sensitivity_selection.get().output[0])[:1],
        ),
        cells=lambda w: expand(
            f"{SENS}/cells/{{analysis}}/{{shoulder}}.tsv",
            analysis=["ratio", "nodes"],
            shoulder=drawn_ids(checkpoints.sensitivity_selection.get().output[0])[:1],
        ),
    output:
        f"{SENS}/cache_check.tsv",
    params:
        analyses=["ratio", "nodes"],
        grids=config["sensitivity"]["grids"],
        run=GEOMETRY_RUN,
    log:
        "logs/sensitivity/cache_check.log",
    benchmark:
        "benchmarks/sensitivity/cache_check.tsv"
    script:
        "../scripts/sensitivity_cache_check.py"


for _analysis, (_num, _stem) in SENS_FIGURES.items():

    rule:
        name:
            _stem
        input:
            f"{SENS}/{_analysis}.tsv",
        output:
            report(fig(_stem), caption=f"../report/{_num}.rst", category="4.2 Verification and sensitivity"),
        params:
            analysis=_analysis,
            style=config["figures"],
        log:
            f"logs/figures/{_num}.log",
        benchmark:
            f"benchmarks/figures/{_num}.tsv"
        script:
            "../scripts/sensitivity_figure.py"


# Join `all` / `figures` only once the geometry stage exists: some rule makes (or there is) the
# checked geometry sheet and some rule makes results/geometry/cohort.tsv. Until then `snakemake -n` plans
# without these jobs; the rules can still be targeted.
if all(
    Path(p).exists() or any(r.is_producer(p) for r in workflow.rules)
    for p in (GEOMETRY_SHEET, f"{GEOMETRY_DIR}/cohort.tsv")
):
    _sens = [a for a in config["sensitivity"].get("analyses", SENS_ANALYSES)]
    register(
        outputs=[f"{VER}/virtual_surgery.tsv"] + [f"{SENS}/{a}{t}.tsv" for a in _sens for t in ("", "_table")],
        figures=[SENS_FIGURES[a][1] for a in _sens],
    )
