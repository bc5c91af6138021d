"""Provenance of a build: commit, package versions, config hash and files, the settings that differ
from the defaults, raw-input checksums, times."""

from __future__ import annotations

import datetime as dt
import hashlib
import json
import os
import platform
import subprocess
from collections.abc import Iterable, Mapping
from importlib import metadata
from pathlib import Path

import pandas as pd

PACKAGES = (
    "rtsa", "snakemake", "numpy", "pandas", "scipy", "pingouin", "statsmodels", "pydicom",
    "trimesh", "fast_simplification", "scikit-image", "shapely", "matplotlib", "opensim",
    "pyarrow", "Jinja2", "docutils", "weasyprint",
)


def git_state(repo: str | Path) -> dict:
    """Commit of the checkout and whether its tracked files are unchanged ("clean")."""
    def run(*args):
        return subprocess.run(["git", *args], cwd=repo, capture_output=True, text=True, check=True).stdout.strip()

    try:
        commit = run("rev-parse", "HEAD")
        dirty = run("status", "--porcelain", "--untracked-files=no")
    except (OSError, subprocess.CalledProcessError):
        return {"commit": "unknown (not a git checkout)", "clean": None, "changed_files": []}
    changed = [line[3:] for line in dirty.splitlines() if line.strip()]
    return {"commit": commit, "clean": not changed, "changed_files": changed}


def package_versions(names: Iterable[str] = PACKAGES) -> pd.DataFrame:
    rows = []
    for name in names:
        try:
            version = metadata.version(name)
        except metadata.PackageNotFoundError:
            version = "not installed"
        rows.append({"package": name, "version": version})
    rows.append({"package": "python", "version": platform.python_version()})
    return pd.DataFrame(rows)


def config_hash(config: Mapping) -> str:
    """SHA-256 of the effective config (after defaults), as canonical JSON."""
    blob = json.dumps(config, sort_keys=True, default=str, separators=(",", ":")).encode()
    return hashlib.sha256(blob).hexdigest()


def sha256_file(path: str | Path, chunk: int = 1 << 20) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        while block := fh.read(chunk):
            h.update(block)
    return h.hexdigest()


#: the folders a run writes below its working directory (never raw input)
WORKFLOW_FOLDERS = ("results", "logs", "benchmarks", ".snakemake")


def raw_input_checksums(paths: Iterable[str | Path], root: str | Path = ".", *, depth: int | None = None) -> pd.DataFrame:
    """SHA-256 and size of every file under the given files/folders (sorted by the path shown).

    A path is shown relative to ``root`` (the checkout) when the file lies under it; a file
    outside it relative to the parent of the given folder it was found in, i.e. from that
    folder's name on (``study/radiographs/R001.dcm``: relative to the data root); a file given by
    itself outside the checkout by its name. A machine's absolute path is never shown.

    With ``depth``, a column ``folder`` names the folder each file is summarised under
    (:func:`summarise_by_folder`): the file's own folder, cut off ``depth`` levels below the
    given folder it was found in (the most specific one); a file given by itself is
    summarised under its own folder. ``depth`` 0 gives one row per given folder.

    A given folder that is ``root`` itself (a study folder whose sheet lies at its top) is walked
    without the workflow's own folders (:data:`WORKFLOW_FOLDERS`: the results, logs, benchmarks and
    Snakemake's state are no raw input)."""
    roots = {Path(os.path.abspath(root)), Path(root).resolve()}
    # resolved file -> (the file's absolute path as found, the given folder's absolute path or None)
    found: dict[Path, tuple[Path, Path | None]] = {}
    for p in paths:
        p = Path(p)
        if p.is_dir():
            given = Path(os.path.abspath(p))
            at_root = p.resolve() in roots
            for f in p.rglob("*"):
                if at_root and f.relative_to(p).parts[0] in WORKFLOW_FOLDERS:
                    continue
                if f.is_file():
                    key = f.resolve()
                    held = found.get(key)
                    if held is None or held[1] is None or len(given.parts) > len(held[1].parts):
                        found[key] = (Path(os.path.abspath(f)), given)
        elif p.is_file():
            found.setdefault(p.resolve(), (Path(os.path.abspath(p)), None))

    def shown(path: Path, given: Path | None) -> str:
        for r in roots:
            if path.is_relative_to(r):
                return path.relative_to(r).as_posix()
        if given is None:
            return path.name
        return (Path(given.name) / path.relative_to(given)).as_posix()

    rows = []
    for resolved, (path, given) in found.items():
        row = {"file": shown(path, given), "bytes": resolved.stat().st_size, "sha256": sha256_file(resolved)}
        if depth is not None:
            folder = path.parent if given is None else given.joinpath(*path.parent.relative_to(given).parts[:depth])
            row["folder"] = shown(folder, given)
        rows.append(row)
    rows.sort(key=lambda r: r["file"])
    columns = ["file", "bytes", "sha256"] + (["folder"] if depth is not None else [])
    return pd.DataFrame(rows, columns=columns)


def folder_digest(files: Iterable[tuple[str, str]]) -> str:
    """One SHA-256 for a folder from its files' digests: the SHA-256 of the text with one line
    ``<sha256 of the file>  <path inside the folder>`` per file (two spaces, LF line ends), the
    lines sorted by path (code-point order, i.e. the byte order of UTF-8). It is the digest of
    ``sha256sum``'s output for the sorted file list, run inside the folder:
    ``find . -type f -printf '%P\\n' | LC_ALL=C sort | xargs sha256sum | sha256sum``.
    ``files``: (path inside the folder, sha256 hex) pairs."""
    lines = "".join(f"{digest}  {name}\n" for name, digest in sorted(files))
    return hashlib.sha256(lines.encode("utf-8")).hexdigest()


def summarise_by_folder(files: pd.DataFrame) -> pd.DataFrame:
    """One row per ``folder`` of :func:`raw_input_checksums` (``depth`` given): its number of
    files, their total size and the combined digest of :func:`folder_digest` (paths inside the
    folder), so that a changed, added, removed or renamed file changes its folder's digest."""
    rows = []
    for folder, group in files.groupby("folder", sort=True):
        prefix = folder.rstrip("/") + "/"
        inside = [(f[len(prefix):] if f.startswith(prefix) else f, d) for f, d in zip(group["file"], group["sha256"])]
        rows.append({"folder": folder, "files": int(len(group)), "bytes": int(group["bytes"].sum()),
                     "sha256": folder_digest(inside)})
    return pd.DataFrame(rows, columns=["folder", "files", "bytes", "sha256"])


def benchmark_times(benchmark_dir: str | Path) -> pd.DataFrame:
    """Run time of every job from Snakemake's benchmark files, by stage (first folder)."""
    root = Path(benchmark_dir)
    rows = []
    for f in sorted(root.rglob("*.tsv")) if root.is_dir() else []:
        try:
            b = pd.read_csv(f, sep="\t")
        except (pd.errors.ParserError, pd.errors.EmptyDataError):
            continue
        if "s" not in b.columns or b.empty:
            continue
        rel = f.relative_to(root)
        rows.append({"stage": rel.parts[0] if len(rel.parts) > 1 else "", "job": rel.with_suffix("").as_posix(),
                     "seconds": float(b["s"].iloc[-1]), "max_rss_mb": float(b.get("max_rss", pd.Series([float("nan")])).iloc[-1])})
    return pd.DataFrame(rows, columns=["stage", "job", "seconds", "max_rss_mb"])


def now_utc() -> str:
    return dt.datetime.now(dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")


def flat_settings(node: Mapping, prefix: str = "") -> dict[str, str]:
    """Every leaf setting of a config as ``section.key`` -> its value as JSON (keys sorted: the
    order a file writes them in is not a difference)."""
    out = {}
    for key, value in node.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping) and value:
            out.update(flat_settings(value, name + "."))
        else:
            out[name] = json.dumps(value, sort_keys=True, default=str)
    return out


def config_differences(config: Mapping, defaults: Mapping) -> pd.DataFrame:
    """The settings of ``config`` that differ from ``defaults`` (config/config.yaml): one row per
    leaf setting, its default and its value in this run ("(not set)" where one side lacks it)."""
    a, b = flat_settings(defaults), flat_settings(config)
    rows = [{"setting": k, "default": a.get(k, "(not set)"), "this run": b.get(k, "(not set)")}
            for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k)]
    return pd.DataFrame(rows, columns=["setting", "default", "this run"])


def config_files(paths: Iterable[str | Path], root: str | Path, checkout: str | Path | None = None) -> list[dict]:
    """The config files the run merged, in merge order (the defaults first): each one's name as
    the reader finds it (relative to the run's folder ``root``, else ``checkout/...`` for the
    checkout's, else as given), SHA-256, size and text."""
    root = Path(root).resolve()
    checkout = Path(checkout).resolve() if checkout is not None else None
    out = []
    for given in paths:
        path = Path(given).resolve()
        if path.is_relative_to(root):
            shown = path.relative_to(root).as_posix()
        elif checkout is not None and path.is_relative_to(checkout):
            shown = "checkout/" + path.relative_to(checkout).as_posix()
        else:
            shown = str(given)
        out.append({"file": shown, "sha256": sha256_file(path), "bytes": path.stat().st_size,
                    "text": path.read_text(encoding="utf-8")})
    return out
