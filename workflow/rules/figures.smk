# The numbered figures of the dissertation, from the figure registry (rtsa.figures.registry:
# number, stem, stage, drawing function, input tables, parameters, caption): one rule per stage,
# figures_<stage>, draws every figure of the stage in one job, so that Python and matplotlib
# start once per stage; each figure keeps its own files (one per format) and its caption.
# Figures are drawn from cached tables only, so a style change (config `figures`) re-runs the
# figure jobs and the document, nothing else.

FIGURE_LIST = figure_registry.figures(config)


for _stage, _figs in figure_registry.stage_jobs(FIGURE_LIST).items():

    rule:
        name:
            f"figures_{_stage}"
        input:
            **figure_registry.job_inputs(_figs),
        output:
            **{
                f.stem: report(
                    figure_registry.files(config, f.stem), caption=f"../../{f.caption}", category=f.category
                )
                for f in _figs
            },
        log:
            f"logs/figures/{_stage}.log",
        benchmark:
            f"benchmarks/figures/{_stage}.tsv"
        # the jobs of many figures (msk, surgery: about 15 s of CPU each) start first
        priority: RES.figure_job_priority(len(_figs))
        # on a cluster, one job can run several stages' figure jobs (--group-components figures=N)
        group:
            RES.GROUP_FIGURES
        threads: 1
        resources:
            mem_mb=RES.MEM_LARGE_MB,
            runtime=RES.runtime_min(RES.FIGURE_S * len(_figs)),
        params:
            figures=figure_registry.job_specs(_figs),
            style=figure_registry.style_params(config),  # the style section, keys sorted
        script:
            "../scripts/figure.py"


register(figures=figure_registry.enabled_stems(FIGURE_LIST))
