# One rule per numbered figure of the dissertation, from the figure registry
# (rtsa.figures.registry: number, stem, stage, drawing function, input tables, parameters,
# caption). Rule name = file stem; figures are drawn from cached tables only, so a style change
# (config `figures`) re-runs the figure jobs and the document, nothing else.

FIGURE_LIST = figure_registry.figures(config)


for _f in FIGURE_LIST:

    rule:
        name:
            _f.stem
        input:
            **_f.inputs,
        output:
            report(fig(_f.stem), caption=f"../../{_f.caption}", category=_f.category),
        params:
            draw=_f.draw,
            kwargs=dict(_f.params),
            dtypes={k: dict(v) for k, v in _f.dtypes.items()},
            lists=[k for k, v in _f.inputs.items() if isinstance(v, list)],
            style=config["figures"],
        # many small jobs: on a cluster, one job runs several of them (--group-components figures=N)
        group:
            "figures"
        threads: 1
        resources:
            mem_mb=1024,
            runtime=2,
        log:
            f"logs/figures/{_f.stem}.log",
        benchmark:
            f"benchmarks/figures/{_f.stem}.tsv"
        script:
            "../scripts/figure.py"


register(figures=[f.stem for f in FIGURE_LIST if f.enabled])
