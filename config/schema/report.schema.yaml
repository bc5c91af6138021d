$schema: "https://json-schema.org/draft/2020-12/schema"
title: report section
description: The dissertation document (stage 7).
type: object
additionalProperties: false
required: [pdf]
properties:
  pdf:
    type: boolean
    description: "Also write results/report/dissertation.pdf with WeasyPrint (needs the pango system library)."
