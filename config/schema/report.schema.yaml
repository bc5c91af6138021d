$schema: "https://json-schema.org/draft/2020-12/schema"
title: report section
description: The dissertation document (stage 7).
type: object
additionalProperties: false
required: [pdf, raw_inputs_depth]
properties:
  pdf:
    type: boolean
    description: "Also write results/report/dissertation.pdf with WeasyPrint (needs the pango system library)."
  raw_inputs_depth:
    type: integer
    minimum: 0
    description: "The document's raw-input table has one row per folder, at most this many levels below each raw-input folder (subfolders counted in): files, bytes and one SHA-256 over the sorted per-file digests [levels]; the per-file list is results/report/raw_inputs.tsv."
