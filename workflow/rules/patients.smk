# Each measured shoulder's own virtual RTSA (docs/patients.md): the surgery stage's RTSA edits with
# the shoulder's own COR shift and prolongation (results/geometry/<id>/geometry.json), solved at
# the safe zone's postures; one job per shoulder, so a re-measured shoulder re-solves alone. In
# `all` and the document only with patients.in_document; else the target `patients`.
PAT = patients_targets


rule patients_shoulder:
    """One shoulder's own RTSA state at every angle of the safe-zone trials, active and passive."""
    input:
        geometry=PAT.SHOULDER_GEOMETRY,
        model=PAT.model_file(config),
        trials=PAT.trial_files(config),
        muscles=PAT.MSK_MUSCLES,
        segments=PAT.MSK_SEGMENTS,
    output:
        PAT.SHOULDER_LOAD,
    log:
        "logs/patients/{shoulder}.log",
    benchmark:
        "benchmarks/patients/{shoulder}.tsv"
    group:
        RES.GROUP_MSK
    threads: 1
    resources:
        mem_mb=RES.MEM_MEDIUM_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    params:
        **PAT.shoulder_params(config),
        trials=PAT.trials(config),
    script:
        "../scripts/patients_shoulder.py"


rule patients_interval:
    """One shoulder's load at the corners of its geometry interval (with the uncertainty stage)."""
    input:
        geometry=PAT.SHOULDER_GEOMETRY,
        load=PAT.SHOULDER_LOAD,
        intervals=PAT.UNCERTAINTY_COHORT,
        model=PAT.model_file(config),
        trials=PAT.trial_files(config),
        muscles=PAT.MSK_MUSCLES,
        segments=PAT.MSK_SEGMENTS,
    output:
        PAT.SHOULDER_INTERVAL,
    log:
        "logs/patients/{shoulder}_interval.log",
    benchmark:
        "benchmarks/patients/{shoulder}_interval.tsv"
    group:
        RES.GROUP_MSK
    threads: 1
    resources:
        mem_mb=RES.MEM_MEDIUM_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    params:
        **PAT.shoulder_params(config),
        trials=PAT.trials(config),
    script:
        "../scripts/patients_interval.py"


rule patients_tables:
    """Every shoulder's load against the anatomical one, the grid shortcut checked, the summary, the
    statistics of the predicted load change and the chapter's sentences."""
    input:
        shoulders=lambda wc: expand(PAT.SHOULDER_LOAD, shoulder=geometry_included()),
        intervals=lambda wc: PAT.interval_inputs(geometry_included(), config),
        grid=PAT.GRID_LOAD,
        cohort=PAT.GEOMETRY_COHORT,
    output:
        loads=report(PAT.LOADS, caption="../report/patients_loads.rst", category="Patients"),
        exact_vs_grid=report(PAT.EXACT_VS_GRID, caption="../report/patients_exact_vs_grid.rst", category="Patients"),
        summary=report(PAT.SUMMARY, caption="../report/patients_summary.rst", category="Patients"),
        statistics=report(PAT.STATISTICS, caption="../report/patients_statistics.rst", category="Patients"),
        sentences=PAT.SENTENCES,
    log:
        "logs/patients/tables.log",
    benchmark:
        "benchmarks/patients/tables.tsv"
    localrule: True
    threads: 1
    resources:
        mem_mb=RES.MEM_SMALL_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    params:
        **PAT.table_params(config),
    script:
        "../scripts/patients_tables.py"


rule patients_cards:
    """One printable page per shoulder, linked from the document (one job: the cards read the
    loads table, which every shoulder's solve changes)."""
    input:
        loads=PAT.LOADS,
        exact_vs_grid=PAT.EXACT_VS_GRID,
        grid=PAT.GRID_LOAD,
        cohort=PAT.GEOMETRY_COHORT,
        gallery=PAT.GALLERY_INDEX,
        intervals=PAT.card_intervals(config),
    output:
        cards=directory(PAT.CARDS_DIR),
        index=PAT.CARDS,
        links=PAT.CARD_LINKS,
    log:
        "logs/patients/cards.log",
    benchmark:
        "benchmarks/patients/cards.tsv"
    threads: 1
    resources:
        mem_mb=RES.MEM_SMALL_MB,
        runtime=RES.RUNTIME_SHORT_MIN,
    params:
        posture=PAT.posture(config),
        gallery=lambda wc: PAT.SHOULDER_COMPLEX,  # a pattern the script fills in
        document_dir=PAT.DOCUMENT_DIR,
    script:
        "../scripts/patients_cards.py"


register(outputs=PAT.all_outputs(config))
