# Stage 7: the dissertation document (HTML, and PDF via WeasyPrint), built from the outputs
# that the other rule files registered. Include this file last.
REPORT = report_targets


# the data check (target `check`): every input of every stage with its problems, one table and a
# summary on the terminal; reads the sheets, DICOM headers and CSVs, runs no analysis
rule check_inputs:
    input:
        **REPORT.check_inputs(config),
    output:
        REPORT.CHECK,
    log:
        "logs/check/inputs.log",
    benchmark:
        "benchmarks/check/inputs.tsv"
    localrule: True
    threads: 1
    resources:
        mem_mb=RES.MEM_SMALL_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    params:
        cfg=REPORT.check_params(config),  # its own settings only, keys sorted
        sources=REPORT.check_sources(config),
    script:
        "../scripts/check_inputs.py"


rule report:
    input:
        outputs=stage_outputs(),
        spec=checkout(REPORT.SPEC),
        # the page layout lives in the installed package; a change to it rebuilds the document
        template=REPORT.TEMPLATE,
        captions=REPORT.captions(checkout(".")),
    output:
        html=REPORT.HTML,
        # every raw input file's SHA-256 and size (the document summarises them per folder)
        raw_inputs=REPORT.RAW_INPUTS,
        pdf=REPORT.pdf_outputs(config),
    log:
        "logs/report/dissertation.log",
    benchmark:
        "benchmarks/report/dissertation.tsv"
    threads: RES.REPORT_THREADS
    resources:
        mem_mb=RES.MEM_XLARGE_MB,
        runtime=RES.RUNTIME_MEDIUM_MIN,
    params:
        config=config,
        raw=raw_inputs(),
        figures=figure_stems(),
        chapter_figures=REPORT.chapter_figures(config),
        # the workflow's own files (a study folder's run reads them from the checkout)
        report_dir=lambda wc, input: str(Path(input.spec).parent),  # the captions' folder
        schema_dir=checkout("config/schema"),
        # a study's stages without data: chapter id -> why it is not in this study
        absent=data_source.absent_stages(config),
        # stages on the demo beside the run's own data: the document says so in their chapters
        demo_notices=data_source.demo_notices(config),
        # the config files merged, in order (the defaults, study.yaml, --configfile), and the
        # defaults' settings: the provenance lists both and the settings that differ
        config_files=list(workflow.configfiles),
        defaults=REPORT.defaults(workflow.basedir),
        checkout=workflow.basedir,  # the checkout the run reads its workflow from (its commit, its files)
    script:
        "../scripts/report_build.py"
