$schema: "https://json-schema.org/draft/2020-12/schema"
title: verification of the geometry method by virtual surgery (stage 3, thesis 4.2.11)
description: "Validates config[verification]: the seeded draw of shoulders for Tab. 2 (docs/verification.md). The method itself runs with the geometry stage's settings (config[geometry]) and virtual_surgery switched on."
type: object
additionalProperties: false
properties:
  n_shoulders:
    type: integer
    minimum: 1
    description: "Number of included shoulders of the geometry sheet drawn for the virtual surgeries [shoulders] (thesis 5)."
  seed:
    type: integer
    minimum: 0
    description: "Seed of numpy.random.default_rng for the draw (shoulders sorted by id, drawn without replacement)."
required: [n_shoulders, seed]
