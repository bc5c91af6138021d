"""Every numbered figure of the dissertation, declared once.

A :class:`Figure` says what the workflow and the document need to know about one figure: its
number and file stem, the stage (= the document's chapter) it belongs to, the function that
draws it, the tables it reads (their contracts, :class:`rtsa.io.Table`: read with their dtypes),
the keyword arguments it takes from the config, its caption file and its report category. Everything else reads this list:

* ``workflow/rules/figures.smk`` makes one rule per stage, ``figures_<stage>`` (:func:`stage_jobs`),
  that draws every figure of the stage in one job (Python and matplotlib start once per stage;
  one output file per figure and format, each with its caption in ``snakemake --report``), and
  registers the figures of the enabled stages in the targets ``all`` and ``figures``;
* ``workflow/scripts/figure.py`` draws a stage's figures with :func:`render`;
* the document (:mod:`rtsa.report.document`) places each chapter's figures from
  :func:`by_stage`;
* the tests check the captions, stems and rules against it.

Adding a figure: write the drawing function in ``rtsa.figures.<stage>`` (keyword arguments named
after its input tables, then ``stem`` and ``style``), add one :class:`Figure` below and a caption
``workflow/report/fig<number>.rst``.
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping
from dataclasses import dataclass, field, replace

from rtsa import source
from rtsa.cohort import targets as cohort
from rtsa.io import Table
from rtsa.magnification import targets as magnification
from rtsa.msk import ABDUCTION, ACTIVE, FLEXION, MOTIONS
from rtsa.msk import targets as msk
from rtsa.patients import targets as patients
from rtsa.surgery import fmt, targets as surgery
from rtsa.uncertainty import targets as uncertainty
from rtsa.verification import ANALYSES, targets as verification

CAPTIONS = "workflow/report"
FIGURES = "results/figures"  # the figures' folder: <stem>.<format> for each of config figures.formats


@dataclass(frozen=True)
class Figure:
    number: int
    name: str  # the stem without its "fig<number>_" prefix
    stage: str  # magnification | verification | cohort | msk | surgery | uncertainty (= the document's chapter id)
    draw: str  # "module:function"; called as function(**tables, **params, stem=..., style=...)
    inputs: Mapping[str, Table | list[Table]]  # argument name -> table's contract (a list: a list of tables)
    category: str  # category in `snakemake --report`
    params: Mapping = field(default_factory=dict)  # further keyword arguments (from the config)
    enabled: bool = True  # in `all` / `figures` with this config (the rule exists either way)

    @property
    def stem(self) -> str:
        return f"fig{self.number}_{self.name}"

    @property
    def caption(self) -> str:
        return f"{CAPTIONS}/fig{self.number}.rst"

    def file(self, fmt: str = "png") -> str:
        """The figure's file of one format (relative to the working directory)."""
        return f"{FIGURES}/{self.stem}.{fmt}"


def _magnification(config) -> list[Figure]:
    common = {"cohort": magnification.COHORT, "statistics": magnification.STATISTICS}
    kw = dict(stage="magnification", category="5.1 Magnification")
    return [
        Figure(71, "magnification_histogram", draw="rtsa.figures.magnification:fig71_histogram", inputs=common, **kw),
        Figure(72, "magnification_regression", draw="rtsa.figures.magnification:fig72_regression",
               inputs={**common, "lines": magnification.FIT_LINES}, **kw),
        # beyond the thesis: the automatic reading of the implant's edges
        Figure(108, "magnification_auto_bland_altman", draw="rtsa.figures.magnification:fig108_auto_bland_altman",
               inputs={"per_image": magnification.PER_IMAGE, "agreement": magnification.AGREEMENT_AUTO},
               params={"main_observer": config["magnification"]["main_observer"],
                       "auto_observer": config["magnification"]["auto_observer"]},
               stage="magnification", category="5.1 Magnification"),
    ]


def _sensitivity(config) -> list[Figure]:
    run = set(verification.analyses(config))
    # Fig. 51-55 are the thesis's Tab. 3-7; the resection analysis is beyond the thesis (109)
    number = {a: (51 + i if i < 5 else 109) for i, a in enumerate(ANALYSES)}
    return [Figure(number[a], f"sensitivity_{a}", stage="verification", draw="rtsa.figures.sensitivity:sensitivity_figure",
                   inputs={"long": verification.SENS_LONG.format(analysis=a)}, params={"analysis": a},
                   category="4.2 Verification and sensitivity",
                   enabled=a in run)
            for a in ANALYSES]


def _cohort(config) -> list[Figure]:
    c = config["cohort"]
    common = {"cohort": cohort.INPUT, "statistics": cohort.STATISTICS}
    kw = dict(stage="cohort", category="5.2 Geometry")
    mod = "rtsa.figures.cohort"
    bins = {"bin_mm": c["histogram_bin_mm"]}
    return [
        Figure(73, "cor_shift_histogram", draw=f"{mod}:fig73_cor_histogram", inputs=common, params=bins, **kw),
        Figure(74, "prolongation_histogram", draw=f"{mod}:fig74_prolongation_histogram", inputs=common, params=bins,
               **kw),
        Figure(75, "prolongation_by_sex", draw=f"{mod}:fig75_sex", inputs=common, **kw),
        Figure(76, "prolongation_by_side", draw=f"{mod}:fig76_side", inputs=common, **kw),
        Figure(77, "prolongation_by_glenosphere", draw=f"{mod}:fig77_glenosphere", inputs=common, **kw),
        Figure(78, "prolongation_by_indication", draw=f"{mod}:fig78_indication", inputs=common,
               params={"order": c["anova"]["indication"]["order"]}, **kw),
        Figure(79, "prolongation_by_surgeon", draw=f"{mod}:fig79_surgeon", inputs=common,
               params={"order": c["anova"]["surgeon"]["order"]}, **kw),
        Figure(80, "prolongation_correlations", draw=f"{mod}:fig80_pearson",
               inputs={**common, "lines": cohort.FIT_LINES}, **kw),
        Figure(81, "correlation_matrix", draw=f"{mod}:fig81_correlation_matrix",
               inputs={"correlations": cohort.CORRELATIONS}, params={"alpha": c["alpha"]}, **kw),
    ]


def _msk(config) -> list[Figure]:
    on = msk.msk_enabled(config)
    curves = {"curves": msk.CURVES}
    mod = "rtsa.figures.msk"
    out = [Figure(64 + i, f"msk_{m}_force_length", stage="msk", draw=f"{mod}:force_length", inputs=curves,
                  params={"model": m}, category="4.4 Muscle models", enabled=on)
           for i, m in enumerate(msk.CURVE_MODELS)]
    out.append(Figure(68, "msk_tendon_force_length", stage="msk", draw=f"{mod}:tendon_curves", inputs=curves,
                      category="4.4 Muscle models", enabled=on))
    for first, kind, name, fn in ((82, "models", "load_models", "load_by_model"),
                                  (85, "muscles", "muscle_forces", "muscle_forces"),
                                  (88, "trials", "load_trials", "load_by_trial")):
        for i, motion in enumerate(MOTIONS):
            out.append(Figure(first + i, f"msk_{name}_{motion}", stage="msk", draw=f"{mod}:{fn}",
                              inputs={"tables": msk.figure_load_inputs(config, motion, kind)},
                              params={"motion": motion, "x_axis": config["msk"]["x_axis"][motion]},
                              category="5.3 Joint load", enabled=on))
    return out


def _surgery(config) -> list[Figure]:
    on = msk.msk_enabled(config)  # the virtual RTSA runs on the msk stage's model
    s, x_axis = config["surgery"], config["msk"]["x_axis"]
    mod = "rtsa.figures.surgery"
    rtsa_kw = dict(stage="surgery", category="5.5 Virtual RTSA", enabled=on)
    zone_kw = dict(stage="surgery", category="5.6 Safe zone", enabled=on)
    out = []
    for i, motion in enumerate(MOTIONS):
        for first, state in ((91, "no_rc"), (94, "rtsa")):
            out.append(Figure(first + i, f"surgery_{state}_{motion}", draw=f"{mod}:load_before_after",
                              inputs={"comp": surgery.comparison(state)},
                              params={"motion": motion, "x_axis": x_axis[motion]}, **rtsa_kw))
        out.append(Figure(97 + i, f"surgery_components_{motion}", draw=f"{mod}:components_planes",
                          inputs={"comp": surgery.comparison("rtsa")}, params={"motion": motion}, **rtsa_kw))
    trial = s["comparison_trials"][ABDUCTION]
    active = {"mode": ACTIVE, "model": s["model"], "trial": trial}
    out.append(Figure(100, "surgery_muscle_forces_abduction", draw=f"{mod}:muscle_forces_before_after",
                      inputs={"before": surgery.load_table("anatomical", **active),
                              "after": surgery.load_table("rtsa", **active)},
                      params={"x_axis": x_axis[ABDUCTION]}, **rtsa_kw))
    for i, motion in enumerate((ABDUCTION, FLEXION)):
        if motion not in s["safe_zone"]["trials"]:
            continue
        for k, angle in enumerate(s["safe_zone"]["angles_deg"][:3]):
            out.append(Figure(101 + 3 * i + k, f"safe_zone_{motion}_{fmt(angle).replace('.', 'p')}deg",
                              draw=f"{mod}:safe_zone_map", inputs={"grid": surgery.GRID_LOAD, "states": surgery.STATES},
                              params={"motion": motion, "angle": float(angle),
                                      "levels": s["safe_zone"]["contour_levels"]}, **zone_kw))
    out.append(Figure(107, "surgery_muscle_forces_prolongation", draw=f"{mod}:muscle_forces_prolongations",
                      inputs={"a": surgery.load_table("fig107_a", **active), "b": surgery.load_table("fig107_b", **active),
                              "states": surgery.STATES},
                      params={"x_axis": x_axis[ABDUCTION]}, **zone_kw))
    return out


def _uncertainty(config) -> list[Figure]:
    # beyond the thesis, on demand: in `all` and the document only with uncertainty.in_document
    u = config["uncertainty"]
    return [Figure(110, "uncertainty_intervals", stage="uncertainty", draw="rtsa.figures.uncertainty:fig110_intervals",
                   inputs={"cohort": uncertainty.COHORT}, params={"components": list(u["components"]), "level": u["level"]},
                   category="Uncertainty", enabled=uncertainty.in_document(config))]


def _patients(config) -> list[Figure]:
    # beyond the thesis: each shoulder's own RTSA (in `all` and the document with patients.in_document)
    s, mode = config["surgery"], config["patients"]["posture"]["mode"]
    kw = dict(stage="patients", category="Patients", enabled=patients.in_default_run(config))
    zone = [m for m in (ABDUCTION, FLEXION) if m in s["safe_zone"]["trials"]]
    out = [Figure(112 + i, f"patients_safe_zone_{motion}", draw="rtsa.figures.patients:patients_on_safe_zone",
                  inputs={"grid": patients.GRID_LOAD, "loads": patients.LOADS},
                  params={"motion": motion, "angles": [float(a) for a in s["safe_zone"]["angles_deg"]][:3],
                          "mode": mode, "levels": s["safe_zone"]["contour_levels"]}, **kw)
           for i, motion in enumerate(zone)]
    out.append(Figure(114, "patients_load_ratio", draw="rtsa.figures.patients:load_ratio_vs_prolongation",
                      inputs={"loads": patients.LOADS}, params={"motions": zone, "mode": mode}, **kw))
    return out


def _centring(config) -> list[Figure]:
    # beyond the thesis, demo only: the errors against the films' centring difference (target `centring`)
    return [Figure(111, "sensitivity_centring", stage="centring", draw="rtsa.figures.centring:fig111_centring",
                   inputs={"long": verification.CENTRING_LONG},
                   category="4.2 Verification and sensitivity", enabled=verification.centring_in_document(config))]


def figures(config) -> list[Figure]:
    """Every numbered figure with this configuration's inputs and parameters, by number."""
    out = (_magnification(config) + _sensitivity(config) + _cohort(config) + _msk(config) + _surgery(config)
           + _uncertainty(config) + _patients(config) + _centring(config))
    numbers = [f.number for f in out]
    if len(set(numbers)) != len(numbers):
        raise ValueError(f"figure numbers declared twice: {sorted({n for n in numbers if numbers.count(n) > 1})}")
    # a study's stage without data (rtsa.source.stage_runs) has no figures in `all`
    out = [f if source.stage_runs(config, f.stage) else replace(f, enabled=False) for f in out]
    return sorted(out, key=lambda f: f.number)


def style_params(config) -> dict:
    """The figure jobs' style (config ``figures``), keys sorted: their order re-runs no figure."""
    return source.canonical(config["figures"])


def files(config, stem: str) -> list[str]:
    """The files of one figure: one per format of config figures.formats."""
    return [f"{FIGURES}/{stem}.{fmt_}" for fmt_ in config["figures"]["formats"]]


def stage_files(config, stage: str) -> list[str]:
    """The files of every figure of ``stage`` (enabled in ``all`` or not)."""
    return [f for fig in figures(config) if fig.stage == stage for f in files(config, fig.stem)]


def on_demand_target(config, stage: str, tables: list[str]) -> list[str]:
    """What an on-demand target rule (``uncertainty``, ``centring``) collects: the stage's tables
    and its figures; nothing when the configuration makes no tables of it (the centring analysis
    on real data)."""
    return list(tables) + stage_files(config, stage) if tables else []


def by_stage(figure_list) -> dict[str, list[str]]:
    """Stage (= chapter id) -> the stems of its figures (of :func:`figures`), by number."""
    out: dict[str, list[str]] = {}
    for f in figure_list:
        out.setdefault(f.stage, []).append(f.stem)
    return out


def stage_jobs(figure_list) -> dict[str, list[Figure]]:
    """Stage -> the figures its one job (rule ``figures_<stage>``) draws: the enabled figures of
    the stage, or all of them when none is enabled (a switched-off stage keeps its rule, which is
    never asked for by ``all``)."""
    out: dict[str, list[Figure]] = {}
    for stage, stems in by_stage(figure_list).items():
        figs = [f for f in figure_list if f.stem in stems]
        out[stage] = [f for f in figs if f.enabled] or figs
    return out


def job_input_name(figure: Figure, name: str) -> str:
    """The name of a figure's input table among the inputs of its stage's job."""
    return f"{figure.stem}__{name}"


def job_inputs(figure_list) -> dict[str, str | list[str]]:
    """The input tables of one stage job that draws ``figure_list``, by :func:`job_input_name`."""
    return {job_input_name(f, k): v for f in figure_list for k, v in f.inputs.items()}


def job_specs(figure_list) -> list[dict]:
    """The ``figures`` parameter of one stage job: :func:`job_spec` of each figure it draws."""
    return [job_spec(f) for f in figure_list]


def enabled_stems(figure_list) -> list[str]:
    """The stems of the figures in `all` and `figures` with this configuration, by number."""
    return [f.stem for f in figure_list if f.enabled]


def job_spec(figure: Figure) -> dict:
    """What the stage job's script needs to draw one figure (plain values, for ``params``)."""
    return {"stem": figure.stem, "draw": figure.draw, "kwargs": dict(figure.params),
            "tables": dict(figure.inputs),
            "inputs": {name: job_input_name(figure, name) for name in figure.inputs},
            "lists": [k for k, v in figure.inputs.items() if isinstance(v, list)]}


def render(draw: str, inputs: Mapping[str, str | list[str]], params: Mapping, tables: Mapping, stem: str,
           style: Mapping | None):
    """Read the input tables (``inputs``: argument name -> file or files) with their contracts
    (``tables``: argument name -> :class:`rtsa.io.Table`, or a list of them) and call the drawing
    function; returns the files written."""

    def read(name, path, i=None):
        table = tables[name] if i is None else tables[name][i]
        return table.read(path)

    frames = {name: [read(name, p, i) for i, p in enumerate(paths)] if isinstance(paths, (list, tuple))
              else read(name, paths) for name, paths in inputs.items()}
    module, function = draw.split(":")
    return getattr(importlib.import_module(module), function)(**frames, **params, stem=stem, style=style)
