# The numbered figures of the dissertation, from the figure registry (rtsa.figures.registry:
# number, stem, stage, drawing function, input tables, parameters, caption): one rule per stage,
# figures_<stage>, draws every figure of the stage in one job, so that Python and matplotlib
# start once per stage; each figure keeps its own files (one per format) and its caption.
# Figures are drawn from cached tables only, so a style change (config `figures`) re-runs the
# figure jobs and the document, nothing else.

FIGURE_LIST = figure_registry.figures(config)
FIGURE_JOB_FIRST = 10  # figures in a stage job from which it is scheduled before the others


for _stage, _figs in figure_registry.stage_jobs(FIGURE_LIST).items():

    rule:
        name:
            f"figures_{_stage}"
        input:
            **{figure_registry.job_input_name(f, k): v for f in _figs for k, v in f.inputs.items()},
        output:
            **{f.stem: report(fig(f.stem), caption=f"../../{f.caption}", category=f.category) for f in _figs},
        params:
            figures=[figure_registry.job_spec(f) for f in _figs],
            style=config["figures"],
        # on a cluster, one job can run several stages' figure jobs (--group-components figures=N)
        group:
            "figures"
        # the two jobs of many figures (msk, surgery: about 15 s of CPU each) start first, so that
        # the short ones and the gallery fill the other core instead of one of them running last
        priority: 1 if len(_figs) >= FIGURE_JOB_FIRST else 0
        threads: 1
        resources:
            mem_mb=1536,
            runtime=RES.runtime_min(RES.FIGURE_S * len(_figs)),
        log:
            f"logs/figures/{_stage}.log",
        benchmark:
            f"benchmarks/figures/{_stage}.tsv"
        script:
            "../scripts/figure.py"


register(figures=[f.stem for f in FIGURE_LIST if f.enabled])
