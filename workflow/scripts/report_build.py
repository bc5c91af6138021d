from rtsa.report import build_report
from rtsa.runlog import logged

with logged(snakemake.log[0]) as log:
    build_report(
        snakemake.input.spec,
        snakemake.params.config,
        root=".",
        report_dir=snakemake.params.report_dir,
        schema_dir=snakemake.params.schema_dir,
        checkout=snakemake.params.checkout,  # the commit of the checkout, also from a study folder
        absent=snakemake.params.absent,
        demo_notices=snakemake.params.demo_notices,
        config_files=snakemake.params.config_files,
        defaults=snakemake.params.defaults,
        raw_inputs=snakemake.params.raw,
        html_path=snakemake.output.html,
        inputs_tsv=snakemake.output.raw_inputs,
        pdf_path=snakemake.output.pdf[0] if snakemake.output.pdf else None,
        expected_figures=snakemake.params.figures,
        chapter_figures=snakemake.params.chapter_figures,
        registered=list(snakemake.input.outputs),
        workers=snakemake.threads,  # the figures' embedded copies side by side
        log=log,
    )
