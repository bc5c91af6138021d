$schema: "https://json-schema.org/draft/2020-12/schema"
title: study section
description: A study folder's run (docs/own-study.md).
type: object
additionalProperties: false
required: [active]
properties:
  active:
    type: boolean
    description: "true: a stage whose data are not configured (empty data.<section>.sheet) is absent from the run and the document instead of running on the demo (data.<section>.demo: true asks for the demo). Set by the workflow when the working directory holds study.yaml."
