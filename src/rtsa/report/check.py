"""The data check (target ``check``, docs/own-study.md): every input of every stage with its
problems, in one table and a short summary, without running an analysis.

It reads what the stages read first - the sheets, the DICOM headers (not the pixels), the
observers' annotation and segmentation CSVs - through the stages' own readers, so a problem it
lists is the one the run would record or stop on: a radiograph or shoulder the sheet flags or whose
covariate lies outside ``plausibility``, a missing file, a missing annotation of the main observer,
points outside the image (coordinates not in pixels), a pixel spacing whose film would be
implausibly large or small (``plausibility.image_field_mm``), a magnification outside its range.
Beside the inputs it states what they allow: the observers per radiograph and whether an ICC is
possible, the included shoulders against the seeded draws (``verification.n_shoulders``,
``sensitivity.n_shoulders``), the cohort's group sizes against its tests, and for every stage
whether it runs on the study's data, on the generated demo, or not at all.

One row per input and check: ``status`` is ``ok``, ``excluded`` (a recorded exclusion: the run
leaves the input out and says why), ``problem`` (an analysis would be "not computable", or the run
would stop) or ``info``.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from rtsa import source
from rtsa.errors import InputDataError

COLUMNS = ["stage", "item", "check", "status", "value", "detail"]
STATUSES = ("ok", "excluded", "problem", "info")
#: the stages whose data source the check states, in the document's order
STAGES = ("magnification", "geometry", "verification", "sensitivity", "cohort", "uncertainty", "msk", "surgery", "patients")


def check_params(config) -> dict:
    """What the check job uses of the config (its keys sorted: the order a study writes them in does
    not matter): the data sections, the study switch and the settings the readers and counts use."""
    m, g = config["magnification"], config["geometry"]
    used = {
        "data": config["data"], "study": config["study"], "plausibility": config["plausibility"],
        "magnification": {k: m[k] for k in ("true_diameter_mm", "spacing_tag", "spacing_fallback", "device_correction",
                                             "min_points_per_edge", "max_edge_angle_deg", "main_observer",
                                             "readings", "auto_observer", "icc_include_main_observer")}
        | {"autoread_enabled": bool(m["autoread"]["enabled"])},
        "geometry": {k: g[k] for k in ("min_contour_points", "segmentation_unit", "magnification_range_pct")},
        "verification": {"n_shoulders": config["verification"]["n_shoulders"]},
        "sensitivity": {"n_shoulders": config["sensitivity"]["n_shoulders"],
                        "analyses": list(config["sensitivity"]["analyses"])},
        "cohort": {k: config["cohort"][k] for k in ("ttests", "anova", "pearson")},
    }
    return source.canonical(used)


def _row(stage, item, check, status, value="", detail="") -> dict:
    assert status in STATUSES, status
    return {"stage": stage, "item": str(item), "check": check, "status": status, "value": str(value),
            "detail": str(detail)}


def _rel(path, root) -> str:
    """A path as the study names it: relative to the study folder (the working directory)."""
    try:
        return str(Path(path).resolve().relative_to(Path(root).resolve()))
    except ValueError:
        return str(path)


def _field_problem(spacing_mm, rows: int, columns: int, rng) -> tuple[str, str | None]:
    """The film's size in mm from its spacing (value text) and why it is implausible (or None)."""
    height, width = rows * float(spacing_mm[0]), columns * float(spacing_mm[1])
    value = f"{float(spacing_mm[1]):.4g} mm/px, {columns} x {rows} px = {width:.0f} x {height:.0f} mm"
    longer = max(height, width)
    lo, hi = float(rng[0]), float(rng[1])
    if lo <= longer <= hi:
        return value, None
    return value, (f"the film's longer side {longer:.0f} mm lies outside {lo:g} to {hi:g} mm (config "
                   f"plausibility.image_field_mm): is the pixel spacing in mm (config magnification.spacing_tag)?")


# --------------------------------------------------------------------------- where each stage's data come from
def source_rows(cfg: dict) -> list[dict]:
    """One row per stage: its data (the study's, the generated demo, or absent, and why)."""
    absent = source.absent_stages(cfg)
    notices = source.demo_notices(cfg)
    rows = []
    for stage in STAGES:
        if stage in ("msk", "surgery"):
            model = cfg["data"]["msk"]["model_dir"]
            rows.append(_row(stage, "stage", "data", "ok" if model else "info",
                             "OpenSim model" if model else "absent",
                             f"data.msk.model_dir = {model}" if model else "no model configured (data.msk.model_dir "
                             "is empty): not in this run"))
            continue
        key = "verification" if stage == "sensitivity" else stage
        if key in absent:
            rows.append(_row(stage, "stage", "data", "info", "absent", f"not in this study: {absent[key]}"))
        elif stage == "sensitivity" and not cfg["sensitivity"]["analyses"]:
            rows.append(_row(stage, "stage", "data", "info", "absent", "no analyses (sensitivity.analyses is empty)"))
        elif any(source.uses_demo(cfg, s) for s in source.STAGE_DATA[key]):
            demo = next(s for s in source.STAGE_DATA[key] if source.uses_demo(cfg, s))
            rows.append(_row(stage, "stage", "data", "info", "demo", notices.get(key)
                             or f"the generated demo cohort (data.{demo}.sheet is empty)"))
        else:
            rows.append(_row(stage, "stage", "data", "ok", "study", ", ".join(
                f"data.{s}.sheet = {cfg['data'][s]['sheet']}" for s in source.STAGE_DATA[key])))
    return rows


# --------------------------------------------------------------------------- stage 1
def magnification_rows(cfg: dict, sheet, images_root, annotations, root=".") -> list[dict]:
    """Every radiograph of the sheet: excluded or not (why), its pixel spacing against the film's
    size, each observer's reading (or why it is refused); then the observers, the ICC, the cohort."""
    from rtsa.io import read_radiograph
    from rtsa.magnification import cohort_table, icc_table, measure_study

    m, plaus, stage = cfg["magnification"], cfg["plausibility"], "magnification"
    try:
        table, per_image, exclusions = measure_study(
            sheet, images_root, annotations, true_diameter_mm=m["true_diameter_mm"], spacing_tag=m["spacing_tag"],
            spacing_fallback=m["spacing_fallback"], device_correction=m["device_correction"],
            min_points_per_edge=m["min_points_per_edge"], max_edge_angle_deg=m["max_edge_angle_deg"],
            plausibility=plaus)
    except (InputDataError, ValueError) as exc:  # the sheet itself: the run would stop here
        return [_row(stage, _rel(sheet, root), "sheet", "problem", "", str(exc))]
    rows = [_row(stage, _rel(sheet, root), "sheet", "ok", f"{len(table)} radiographs")]
    whole = exclusions[exclusions["observer"] == ""].set_index("image_id")["reason"]
    for r in table.itertuples(index=False):
        if r.image_id in whole.index:
            why = whole.loc[r.image_id]
            why = why if isinstance(why, str) else "; ".join(why)
            rows.append(_row(stage, r.image_id, "radiograph", "excluded", r.file, why))
            continue
        try:
            rg = read_radiograph(Path(images_root) / r.file, m["spacing_tag"], m["spacing_fallback"],
                                 m["device_correction"])
            value, why = _field_problem(rg.spacing_mm, rg.rows, rg.columns, plaus["image_field_mm"])
            rows.append(_row(stage, r.image_id, "pixel_spacing", "problem" if why else "ok", value,
                             why or f"from {rg.spacing_source}"))
        except InputDataError as exc:  # already an exclusion above; kept for safety
            rows.append(_row(stage, r.image_id, "pixel_spacing", "problem", r.file, str(exc)))
    readers = per_image[["image_id", "observer"]].assign(ok=True)
    refused = exclusions[exclusions["observer"] != ""][["image_id", "observer", "reason"]]
    for r in per_image.itertuples(index=False):
        rows.append(_row(stage, r.image_id, f"reading {r.observer}", "ok", f"{r.magnification_pct:.2f} %",
                         f"edges {r.edge_angle_deg:.1f} deg from parallel"))
    for r in refused.itertuples(index=False):
        rows.append(_row(stage, r.image_id, f"reading {r.observer}", "excluded", "", _rel_text(r.reason, root)))
    main = m["main_observer"]
    read_by = {i: sorted(set(g)) for i, g in pd.concat([readers, refused])[["image_id", "observer"]]
               .groupby("image_id")["observer"]}
    for image_id in table.loc[~table["image_id"].isin(whole.index), "image_id"]:
        observers = read_by.get(image_id, [])
        if main not in observers:
            rows.append(_row(stage, image_id, "annotations", "excluded", ", ".join(observers) or "none",
                             f"not annotated by the main observer '{main}' (config magnification.main_observer): the "
                             "radiograph leaves the cohort"))
        else:
            rows.append(_row(stage, image_id, "annotations", "ok", ", ".join(observers),
                             f"{len(observers)} observer(s)"))
    not_raters = (m["auto_observer"],)
    counts = per_image[~per_image["observer"].isin(not_raters)].groupby("image_id")["observer"].nunique()
    hist = ", ".join(f"{int(n)} image(s) read by {k}" for k, n in counts.value_counts().sort_index().items())
    rows.append(_row(stage, "stage", "observers", "info", hist or "no valid readings",
                     "valid readings per radiograph (the automatic reader not counted)"))
    icc = icc_table(per_image, main, include_main=m["icc_include_main_observer"], not_raters=not_raters).iloc[0]
    rows.append(_row(stage, "stage", "icc", "problem" if pd.isna(icc["icc"]) else "ok",
                     f"{int(icc['n_targets'])} radiographs, {int(icc['n_raters'])} raters", icc["sentence"]))
    cohort, _ = cohort_table(table, per_image, exclusions, main, readings="manual", auto_observer=m["auto_observer"])
    n = len(cohort)
    rows.append(_row(stage, "stage", "cohort", "ok" if n >= 3 else "problem", f"{n} radiographs",
                     "the main observer's valid readings of included radiographs" + (
                         "" if n >= 3 else ": too few for the statistics (they say 'not computable')")))
    head, per, tail = rows[:1], [r for r in rows[1:] if r["item"] != "stage"], [r for r in rows[1:] if r["item"] == "stage"]
    rows = head + sorted(per, key=lambda r: r["item"]) + tail  # one radiograph's rows together (a stable sort)
    if not m["autoread_enabled"]:
        rows.append(_row(stage, "stage", "autoread", "info", "off", "magnification.autoread.enabled: false: no "
                         "automatic readings, the agreement with them is not computable"))
    return rows


def _rel_text(text: str, root) -> str:
    """A reason with the study folder's absolute path made relative."""
    base = str(Path(root).resolve()) + "/"
    return str(text).replace(base, "")


# --------------------------------------------------------------------------- stages 2-4
def geometry_rows(cfg: dict, sheet, sheet_root, root=".") -> tuple[list[dict], pd.DataFrame]:
    """Every shoulder of the sheet: excluded or not (why), its files, each film's spacing and its
    segmentation read (points inside the image, the contours complete); and the included count."""
    from rtsa.geometry import load_radiograph, read_shoulder_sheet
    from rtsa.geometry import targets as geometry_targets
    from rtsa.io import read_radiograph
    from rtsa.plausibility import covariate_problem

    m, g, plaus, stage = cfg["magnification"], cfg["geometry"], cfg["plausibility"], "geometry"
    try:
        df = read_shoulder_sheet(sheet)
    except (InputDataError, ValueError) as exc:
        return [_row(stage, _rel(sheet, root), "sheet", "problem", "", str(exc))], pd.DataFrame()
    rows = [_row(stage, _rel(sheet, root), "sheet", "ok", f"{len(df)} shoulders")]
    included = []
    for r in df.to_dict("records"):
        sid = r["shoulder_id"]
        if r["excluded"]:
            rows.append(_row(stage, sid, "shoulder", "excluded", "", f"flagged in the sheet: "
                             f"{r['exclusion_reason'] or 'excluded'}"))
            continue
        why = covariate_problem(r, plaus)
        if why:
            rows.append(_row(stage, sid, "shoulder", "excluded", "", f"shoulder sheet: {why}"))
            continue
        missing = [c for c in geometry_targets.FILE_COLUMNS if not (Path(sheet_root) / r[c]).exists()]
        if missing:
            rows += [_row(stage, sid, f"file {c}", "problem", r[c], "does not exist: the run stops at the sheet")
                     for c in missing]
            continue
        ok = True
        for film in ("preop", "postop"):
            dicom, seg = Path(sheet_root) / r[f"{film}_radiograph"], Path(sheet_root) / r[f"{film}_segmentation"]
            try:
                rg = read_radiograph(dicom, m["spacing_tag"], m["spacing_fallback"], m["device_correction"])
                value, why = _field_problem(rg.spacing_mm, rg.rows, rg.columns, plaus["image_field_mm"])
                rows.append(_row(stage, sid, f"{film} pixel_spacing", "problem" if why else "ok", value,
                                 why or f"from {rg.spacing_source}"))
                unit = str(r.get("segmentation_unit") or "").strip().lower() or g["segmentation_unit"]
                load_radiograph(dicom, seg, postop=film == "postop", spacing_tag=m["spacing_tag"],
                                spacing_fallback=m["spacing_fallback"], device_correction=m["device_correction"],
                                min_contour_points=g["min_contour_points"], segmentation_unit=unit)
                rows.append(_row(stage, sid, f"{film} segmentation", "ok", r[f"{film}_segmentation"],
                                 f"read in {unit}, inside the film"))
            except (InputDataError, ValueError) as exc:
                ok = False
                rows.append(_row(stage, sid, f"{film} segmentation", "problem", r[f"{film}_segmentation"],
                                 _rel_text(str(exc), root)))
        if ok:
            included.append(sid)
            rows.append(_row(stage, sid, "shoulder", "ok", "", "included"))
    rows.append(_row(stage, "stage", "shoulders", "ok" if included else "problem", f"{len(included)} included",
                     f"of {len(df)} in the sheet"))
    return rows, df[df["shoulder_id"].isin(included)]


def draw_rows(cfg: dict, included: int) -> list[dict]:
    """The seeded draws (verification, sensitivity) against the included shoulders."""
    rows = []
    draws = [("verification", cfg["verification"]["n_shoulders"])]
    if cfg["sensitivity"]["analyses"]:
        draws.append(("sensitivity", cfg["sensitivity"]["n_shoulders"]))
    for stage, n in draws:
        fits = n <= included
        rows.append(_row(stage, "stage", "draw", "ok" if fits else "problem", f"{n} of {included} included",
                         f"config {stage}.n_shoulders" + ("" if fits else f": more than the included shoulders (set "
                                                                         f"{stage}.n_shoulders: {included} or fewer)")))
    return rows


def cohort_rows(cfg: dict, df: pd.DataFrame) -> list[dict]:
    """The cohort's tests against its group sizes (``df``: the included shoulders' sheet rows)."""
    c, rows = cfg["cohort"], []
    for name, t in c["ttests"].items():
        sizes = df[t["column"]].value_counts()
        ns = [int(sizes.get(gr, 0)) for gr in t["groups"]]
        ok = min(ns) >= 2
        rows.append(_row("cohort", name, "t-test", "ok" if ok else "problem",
                         ", ".join(f"{gr}: {n}" for gr, n in zip(t["groups"], ns)),
                         "Welch t-test" + ("" if ok else ": not computable (a group with fewer than 2 shoulders)")))
    for name, a in c["anova"].items():
        sizes = df[a["column"]].value_counts()
        kept = sizes[sizes >= max(int(a["min_group_size"]), 2)]  # a group of one never enters
        ok = len(kept) >= 2 and (kept >= 2).any() and int(kept.sum()) > len(kept)
        rows.append(_row("cohort", name, "anova", "ok" if ok else "problem",
                         ", ".join(f"{k}: {int(v)}" for k, v in sizes.sort_index().items()) or "none",
                         "one-way ANOVA, Tukey HSD" + ("" if ok else ": not computable (fewer than two groups, or "
                                                                     "no group with two shoulders)")))
    for col in c["pearson"]:
        if col not in df:
            continue
        values = pd.to_numeric(df[col], errors="coerce").dropna()
        ok = len(values) >= 3 and values.nunique() > 1
        why = "" if ok else (": not computable (constant over the cohort)" if len(values) >= 3
                             else ": not computable (fewer than 3 shoulders)")
        rows.append(_row("cohort", col, "correlation", "ok" if ok else "problem", f"{len(values)} shoulders",
                         "Pearson r with the outcome" + why))
    return rows


# --------------------------------------------------------------------------- all of it
def check_inputs(cfg: dict, *, magnification: dict | None, geometry: dict | None, root=".") -> pd.DataFrame:
    """The table of the data check (module doc). ``magnification``: the stage's ``sheet``,
    ``images_root`` and ``annotations`` (None: the stage does not run); ``geometry``: ``sheet`` and
    ``root`` (the folder its file columns are relative to); ``root``: the study folder."""
    rows = source_rows(cfg)
    if magnification:
        rows += magnification_rows(cfg, magnification["sheet"], magnification["images_root"],
                                   magnification["annotations"], root)
    if geometry:
        geo, included = geometry_rows(cfg, geometry["sheet"], geometry["root"], root)
        rows += geo + draw_rows(cfg, len(included))
        if len(included):
            rows += cohort_rows(cfg, included)
    return pd.DataFrame(rows, columns=COLUMNS)


def check_summary(table: pd.DataFrame) -> str:
    """A few lines for the terminal: the counts per status and every problem."""
    counts = table["status"].value_counts()
    head = ", ".join(f"{int(counts.get(s, 0))} {s}" for s in STATUSES)
    lines = [f"data check: {len(table)} rows ({head})"]
    for r in table[table["stage"].ne("") & table["check"].eq("data")].itertuples(index=False):
        lines.append(f"  {r.stage}: {r.value}")
    problems = table[table["status"] == "problem"]
    for r in problems.itertuples(index=False):
        lines.append(f"  PROBLEM {r.stage} {r.item} {r.check}: {r.detail}")
    excluded = table[table["status"] == "excluded"]
    if len(excluded):
        lines.append(f"  {len(excluded)} exclusion(s): see the table's rows with status 'excluded'")
    return "\n".join(lines)
