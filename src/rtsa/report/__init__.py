"""The dissertation document: every table and figure of the workflow in one HTML file (and a
PDF of it where WeasyPrint's system libraries are present), with provenance - the git state,
the config's hash, the package versions, every raw input's checksum and the jobs' benchmark
times. The chapters, their texts, tables and sentences come from workflow/report/dissertation.yaml
and the captions; the page layout is the package's template (``targets.TEMPLATE``). The document
job calls :func:`build_report`. The specification names a results table by its
contract (``magnification.ICC``): :mod:`rtsa.report.tables`, the registry of every stage's tables.
File names, and what the document's rule reads: :mod:`rtsa.report.targets`. The data check (target
``check``): :func:`check_inputs`, :func:`check_summary` (:mod:`rtsa.report.check`)."""

from rtsa.exports import MODULE, public

__all__, __getattr__, __dir__ = public(__name__, {
    "targets": (MODULE,),
    "tables": (MODULE,),
    "build": ("build_report",),
    "check": ("check_inputs", "check_summary"),
})
