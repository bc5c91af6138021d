"""Result files: tab-separated tables (fixed float format) and JSON records, created with their folder.

Every output is written atomically (:func:`atomic_path`): to a temporary file in the same
folder, renamed onto the final name only when complete, so a job killed while writing leaves
no truncated file under the output's name. Readers of intermediate files name the file when
it cannot be parsed (:class:`rtsa.errors.InputDataError`).
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pandas as pd

from rtsa.errors import InputDataError


@contextmanager
def atomic_path(path: str | Path):
    """Yield a temporary path beside ``path`` (same folder, same suffix) to write to; on success
    it is renamed onto ``path`` (an atomic replace), on any error it is removed."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=f".part{path.suffix}", dir=path.parent)
    os.close(fd)
    tmp = Path(tmp)
    try:
        yield tmp
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


@contextmanager
def staged_folder(folder: str | Path, entries: list[str]):
    """Yield a temporary folder inside ``folder`` in which to write the files and folders named by
    ``entries``; on success each is renamed into ``folder`` (folders first, then files, each
    replacing what is there), on any error the temporary folder is removed. A job with folder
    outputs (the demo's files, the automatic edge readings, the gallery) killed half-way thus leaves
    no partly filled folder under an output's name (in a test, Snakemake's markers of an
    interrupted job did not stop a half-written output of a job behind a checkpoint from being
    read on resume)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=".staged.", suffix=".part", dir=folder))
    try:
        yield tmp
        missing = [e for e in entries if not (tmp / e).exists()]
        if missing:
            raise FileNotFoundError(f"{folder}: the job wrote no {', '.join(missing)}")
        for entry in sorted(entries, key=lambda e: not (tmp / e).is_dir()):
            source, target = tmp / entry, folder / entry
            if source.is_dir() and target.is_dir() and not target.is_symlink():
                shutil.rmtree(target)
            target.parent.mkdir(parents=True, exist_ok=True)
            os.replace(source, target)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_tsv(df: pd.DataFrame, path: str | Path, float_format: str = "%.6g") -> Path:
    path = Path(path)
    with atomic_path(path) as tmp:
        df.to_csv(tmp, sep="\t", index=False, float_format=float_format)
    return path


def read_tsv(path: str | Path, **kwargs) -> pd.DataFrame:
    """A tab-separated table; a missing or unparsable file is an InputDataError naming it."""
    kwargs.setdefault("keep_default_na", True)
    try:
        return pd.read_csv(path, sep="\t", **kwargs)
    except FileNotFoundError as exc:
        raise InputDataError(path, "table not found") from exc
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise InputDataError(path, f"not a readable tab-separated table ({exc.__class__.__name__}: {exc})") from exc


def _jsonable(obj):
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, (np.floating, np.integer, np.bool_)):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    return obj


def write_json(obj, path) -> None:
    text = json.dumps(_jsonable(obj), indent=1, allow_nan=True)
    with atomic_path(path) as tmp:
        tmp.write_text(text)


def read_json(path):
    """A JSON record; a missing, truncated or otherwise unparsable file is an InputDataError naming it."""
    path = Path(path)
    try:
        return json.loads(path.read_text())
    except FileNotFoundError as exc:
        raise InputDataError(path, "JSON file not found") from exc
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise InputDataError(path, f"not a readable JSON file, truncated or corrupt ({exc}); "
                                   "delete it and run the job that writes it again") from exc

