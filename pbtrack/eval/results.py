"""``results.jsonl``: one JSON line per finished episode, appended the moment it finishes.

Each line is written with one ``write`` on a file opened for appending, then flushed to
disk, so a crash, Ctrl-C or a killed worker loses no finished episode. A line cut short by a
crash mid-write can only be the last one; reading drops it, and :meth:`ResultsLog.repair`
removes it before a resumed suite appends again.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from pbtrack.output.files import write_text


class ResultsLog:
    def __init__(self, path: Path) -> None:
        self.path = path
        self._fd: int | None = None

    def read(self) -> list[dict[str, Any]]:
        """The complete records, in the order written."""
        return self._parse()[0]

    def _parse(self) -> tuple[list[dict[str, Any]], bool]:
        if not self.path.exists():
            return [], False
        records, damaged = [], False
        text = self.path.read_text(encoding="utf-8")
        for line in text.splitlines(keepends=True):
            try:
                if not line.endswith("\n"):
                    raise ValueError("cut short")
                records.append(json.loads(line))
            except ValueError:
                damaged = True  # only a last line cut short by a crash can be damaged
        return records, damaged

    def repair(self) -> int:
        """Rewrite the file without a damaged last line; the number of lines dropped."""
        records, damaged = self._parse()
        if not damaged:
            return 0
        lines = self.path.read_text(encoding="utf-8").splitlines(keepends=True)
        self.rewrite(records)
        return len(lines) - len(records)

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
