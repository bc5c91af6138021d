$schema: "https://json-schema.org/draft/2020-12/schema"
title: cohort statistics (stage 4, thesis 4.7 and 5.2)
description: "Validates config[cohort]: which columns of results/geometry/cohort.tsv are tested, and every threshold of the tests and their words (docs/cohort.md)."
type: object
additionalProperties: false
definitions:
  column_list:
    type: array
    items: {type: string}
    minItems: 1
  ttest:
    type: object
    additionalProperties: false
    required: [column, groups]
    properties:
      column: {type: string, description: "Grouping column of cohort.tsv."}
      groups:
        type: array
        items: {type: string}
        minItems: 2
        maxItems: 2
        description: "The two groups; the difference and Cohen's d are first minus second."
  anova:
    type: object
    additionalProperties: false
    required: [column, min_group_size, order]
    properties:
      column: {type: string, description: "Grouping column of cohort.tsv."}
      min_group_size:
        type: integer
        minimum: 2
        description: "Test-inclusion rule: groups with fewer shoulders than this are left out of the ANOVA and Tukey HSD (still drawn in the figure); at least 2, a group of one has no within-group variance [shoulders]."
      order:
        type: array
        items: {type: string}
        description: "Level order for tables and figures (R factor order); empty = sorted; unlisted groups follow sorted."
properties:
  alpha:
    type: number
    exclusiveMinimum: 0
    exclusiveMaximum: 0.5
    description: "Significance level; confidence intervals are (1 - alpha) [-]."
  outcome:
    type: string
    description: "Column tested by the t-tests, ANOVAs and Pearson correlations (the thesis's humerus prolongation) [mm]."
  descriptive:
    $ref: "#/definitions/column_list"
    description: "Columns with mean, SD, range and Shapiro-Wilk (Fig. 73, 74) [mm]."
  cohens_d:
    type: string
    enum: [t_to_d, unpooled, pooled]
    description: "Cohen's d of the Welch tests: t_to_d = 2t/sqrt(df) (effectsize::t_to_d, the thesis's values); unpooled = effectsize::cohens_d(pooled_sd = FALSE); pooled = cohens_d()."
  ttests:
    type: object
    additionalProperties: false
    required: [sex, side, glenosphere]
    properties:
      sex: {$ref: "#/definitions/ttest"}
      side: {$ref: "#/definitions/ttest"}
      glenosphere: {$ref: "#/definitions/ttest"}
  anova:
    type: object
    additionalProperties: false
    required: [indication, surgeon]
    properties:
      indication: {$ref: "#/definitions/anova"}
      surgeon: {$ref: "#/definitions/anova"}
  pearson:
    $ref: "#/definitions/column_list"
    description: "Predictors correlated with the outcome (Fig. 80)."
  correlation_matrix:
    $ref: "#/definitions/column_list"
    description: "Patient characteristics and geometry changes of the correlation matrix (Fig. 81)."
  effect_sizes:
    type: object
    additionalProperties: false
    required: [source, cohens_d, r, min_df]
    properties:
      source: {type: string, description: "Where the thresholds come from (quoted in docs and report)."}
      cohens_d:
        type: array
        items: {type: number, minimum: 0}
        minItems: 3
        maxItems: 3
        description: "Ascending |d| cut points of very small / small / medium / large [-]."
      r:
        type: array
        items: {type: number, minimum: 0, maximum: 1}
        minItems: 3
        maxItems: 3
        description: "Ascending |r| cut points of very small / small / moderate / large [-]."
      min_df:
        type: number
        minimum: 0
        description: "Below this df (t-test, ANOVA residual, r's n - 2) the sentence's effect size carries a caution (small-sample bias, Hedges' J) [-]."
  histogram_bin_mm:
    type: number
    exclusiveMinimum: 0
    description: "Bin width of the histograms of Fig. 73 and 74 [mm]."
required: [alpha, outcome, descriptive, cohens_d, ttests, anova, pearson, correlation_matrix,
           effect_sizes, histogram_bin_mm]
