"""Atomic file writing: a crash or Ctrl-C never leaves a half-written file under the final name."""

from __future__ import annotations

import contextlib
import csv
import json
import os
import tempfile
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import IO, Any

import numpy as np
import yaml


def umask() -> int:
    """The process's file-mode creation mask (read without changing it for long)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def atomic_open(path: Path, mode: str = "w") -> Iterator[IO[Any]]:
    """Open a temporary file beside ``path``; on success it replaces ``path`` in one step.

    The file gets the mode an ordinary ``open`` would give it (0666 less the umask), not the
    0600 of a temporary file.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    tmp = Path(tmp_name)
    try:
        os.fchmod(fd, 0o666 & ~umask())
        with os.fdopen(
            fd, mode, **({} if "b" in mode else {"encoding": "utf-8", "newline": ""})
        ) as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except OSError as exc:  # disk full and the like: say which file it was
        tmp.unlink(missing_ok=True)
        if exc.filename is None:
            raise OSError(exc.errno, exc.strerror, str(path)) from None
        raise
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_json(path: Path, data: Mapping[str, Any]) -> None:
    with atomic_open(path) as f:
        json.dump(data, f, indent=2, allow_nan=False)
        f.write("\n")


def write_yaml(path: Path, data: Mapping[str, Any]) -> None:
    with atomic_open(path) as f:
        yaml.safe_dump(dict(data), f, sort_keys=False, allow_unicode=True)


def write_text(path: Path, text: str) -> None:
    with atomic_open(path) as f:
        f.write(text)


def write_columns_csv(path: Path, columns: Mapping[str, np.ndarray]) -> None:
    """One row per entry; floats written with ``repr`` so that they read back bit for bit."""
    names = list(columns)
    with atomic_open(path) as f:
        writer = csv.writer(f, lineterminator="\n")
        writer.writerow(names)
        arrays = [columns[name].tolist() for name in names]
        writer.writerows(zip(*arrays, strict=True))


def save_figure(path: Path, figure: Any, **kwargs: Any) -> None:
    """Save a matplotlib figure atomically."""
    with atomic_open(path, "wb") as f:
        figure.savefig(f, format=path.suffix.lstrip("."), **kwargs)
