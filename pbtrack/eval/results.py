"""``results.jsonl``: one JSON line per finished episode, appended the moment it finishes.

Each line is written with one ``write`` on a file opened for appending, then flushed to
disk, so a crash, Ctrl-C or a killed worker loses no finished episode. A line cut short by a
crash mid-write can only be the last one; reading drops it, and :meth:`ResultsLog.repair`
removes it before a resumed suite appends again.
"""

from __future__ import annotations

import fcntl
import json
import logging
import math
import os
from pathlib import Path
from types import TracebackType
from typing import Any

from pbtrack.errors import ScenarioError
from pbtrack.output.files import write_text

log = logging.getLogger(__name__)

LOCK_NAME = ".lock"
"""The file in a suite's folder that ``pbtrack eval`` holds locked while it writes there."""


class FolderLock:
    """An exclusive lock on a suite's folder, held by one ``pbtrack eval`` at a time.

    ``flock`` on ``FOLDER/.lock``: the system releases it when the process ends, however it
    ends, so a killed run never leaves a stale lock behind.
    """

    def __init__(self, folder: Path) -> None:
        self.path = folder / LOCK_NAME
        self._fd: int | None = None
        self._made = False

    def __enter__(self) -> FolderLock:
        self._made = not self.path.exists()
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.read(fd, 64).decode("ascii", "replace").strip()
            os.close(fd)
            raise ScenarioError(
                str(self.path.parent),
                None,
                "another `pbtrack eval` is writing to this folder"
                + (f" (process {holder})" if holder else "")
                + "; wait for it, or choose another --out",
            ) from None
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        self._fd = fd
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if self._fd is not None:
            if exc_type is not None and self._made:  # refused or failed: leave no trace
                self.path.unlink(missing_ok=True)
            os.close(self._fd)  # closing releases the lock
            self._fd = None


def read_manifest(path: Path) -> dict[str, Any]:
    """A suite folder's ``suite.json``; a clear error if it is missing or damaged."""
    _check_regular(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ScenarioError(
            str(path.parent),
            None,
            "holds no suite.json, so which suite its results belong to is unknown; "
            "choose another --out",
        ) from None
    except (ValueError, UnicodeDecodeError) as exc:
        raise ScenarioError(str(path), None, f"is damaged ({exc})") from None
    if not isinstance(data, dict):
        raise ScenarioError(str(path), None, "is damaged (not a JSON object)")
    return data


MAX_RESULTS_BYTES = 4 << 30
"""The largest results.jsonl read [bytes] (a million episodes take about 2 GB)."""


def _check_regular(path: Path) -> None:
    """A file of the folder must be a regular file of a sane size, not a FIFO or a device
    (which would hang or never end)."""
    if path.exists() and not path.is_file():
        raise ScenarioError(str(path), None, "is not a regular file")
    if path.is_file() and path.stat().st_size > MAX_RESULTS_BYTES:
        raise ScenarioError(str(path), None, f"is larger than {MAX_RESULTS_BYTES >> 30} GiB")


_NUMBERS = (
    "capture_time",
    "capture_radius",
    "min_range",
    "los_rmse_all_deg",
    "los_rmse_in_view_deg",
    "detection_rate",
    "tracking_rate",
    "wrong_target_fraction",
    "min_clearance",
    "collisions",
)
"""Metrics the reports compute with: each a finite number or null."""

_REQUIRED = {"id": str, "block": str, "cell": dict, "status": str}


def _check_record(record: Any) -> str | None:
    """What is wrong with a parsed line of results.jsonl, or None."""
    if not isinstance(record, dict):
        return "not a JSON object"
    for key, kind in _REQUIRED.items():
        if not isinstance(record.get(key), kind):
            return f"no {key!r}" if key not in record else f"{key!r} is not a {kind.__name__}"
    if record["status"] not in ("ok", "failed"):
        return f"unknown status {record['status']!r}"
    if not isinstance(record.get("seed"), int) or isinstance(record["seed"], bool):
        return "no integer 'seed'"
    if record["status"] == "ok":
        metrics = record.get("metrics")
        if not isinstance(metrics, dict) or not isinstance(metrics.get("captured"), bool):
            return "an ok episode without 'metrics.captured'"
        time = metrics.get("capture_time")
        if metrics["captured"] and (not isinstance(time, int | float) or isinstance(time, bool)):
            return "a caught episode without a number 'metrics.capture_time'"
        for name in _NUMBERS:
            value = metrics.get(name)
            if value is None:
                continue
            if isinstance(value, bool) or not isinstance(value, int | float):
                return f"'metrics.{name}' is not a number"
            if not math.isfinite(value):
                return f"'metrics.{name}' is not finite"
    return None


class ResultsLog:
    def __init__(self, path: Path) -> None:
        self.path = path
        self._fd: int | None = None

    def read(self) -> list[dict[str, Any]]:
        """The complete records, in the order written (a cut-short last line left out).

        Raises:
            ScenarioError: a damaged line anywhere but last, naming its line number.
        """
        records, cut = self._parse()
        if cut:
            log.warning("%s: left out its last line, cut short", self.path)
        return records

    def _parse(self) -> tuple[list[dict[str, Any]], bool]:
        """The records, and whether the last line was cut short (by a crash mid-write)."""
        if not self.path.exists():
            return [], False
        _check_regular(self.path)
        lines = self.path.read_bytes().split(b"\n")
        cut = lines.pop() != b""  # the text after the last newline: a line cut short
        records = []
        for number, line in enumerate(lines, 1):
            try:
                record: Any = json.loads(line.decode("utf-8"))
                problem = _check_record(record)
            except ValueError as exc:  # UnicodeDecodeError and JSONDecodeError among them
                problem = f"not valid JSON ({exc})"
            if problem:
                raise ScenarioError(
                    f"{self.path}:{number}",
                    None,
                    f"a damaged line ({problem}); remove or repair it to go on",
                )
            records.append(record)
        return records, cut

    def repair(self) -> int:
        """Rewrite the file without a last line cut short; the number of lines dropped."""
        records, cut = self._parse()
        if not cut:
            return 0
        self.rewrite(records)
        return 1

    def rewrite(self, records: list[dict[str, Any]]) -> None:
        """Replace the file's contents with ``records``, atomically."""
        self.close()
        write_text(self.path, "".join(_line(r) for r in records))

    def append(self, record: dict[str, Any]) -> None:
        if self._fd is None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        data = _line(record).encode("utf-8")
        written = os.write(self._fd, data)
        if written != len(data):  # a short write (disk full): finish it or fail loudly
            os.write(self._fd, data[written:])
        os.fsync(self._fd)

    def close(self) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None

    def __enter__(self) -> ResultsLog:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _line(record: dict[str, Any]) -> str:
    return json.dumps(record, allow_nan=False, ensure_ascii=False) + "\n"
