"""Output folders that never overwrite, never mix, and appear only when complete.

A run (or a paper reproduction) writes into a hidden staging folder beside its final one,
``.NAME.partial-XXXXXXXX``, and renames it to its final name in one step when everything in
it is written. So a crash or Ctrl-C never leaves a folder under the final name, and two
runs never write into one folder:

- an explicit ``--out`` must not exist or be an empty folder; it is checked before the run
  and again by the rename itself (POSIX renames a folder onto an empty one only);
- a default name (``runs/NAME-TIMESTAMP``) is taken at the end: when another run took it in
  the meantime, ``-2``, ``-3``, … is added.
"""

from __future__ import annotations

import errno
import os
import re
import secrets
import shutil
import time
from pathlib import Path
from types import TracebackType

from pbtrack import interrupts
from pbtrack.errors import ScenarioError
from pbtrack.output.files import umask

_TAKEN = (errno.EEXIST, errno.ENOTEMPTY)
_NOT_HERE = (
    errno.ENOENT, errno.ENOTDIR, errno.EACCES, errno.EPERM, errno.EROFS, errno.EEXIST,
    errno.ENAMETOOLONG, errno.EINVAL,
)  # fmt: skip
"""Why a folder cannot be made where it was asked for: the place, not the machine (a full
disk or an I/O error stays the environment's failure)."""
MAX_NAME = 80
"""Longest folder name made from a scenario's name [characters]."""


def check_free(path: Path) -> None:
    """Raise a :class:`ScenarioError` unless ``path`` is free for a new output folder: it
    does not exist, or it is an empty folder (other than the current one)."""
    if path.is_symlink() or (path.exists() and not path.is_dir()):
        raise ScenarioError(str(path), None, "is a file, not a folder; choose another --out")
    if not path.exists():
        return
    check_not_current(path)
    if any(path.iterdir()):
        raise ScenarioError(
            str(path),
            None,
            "already exists and is not empty: a run never overwrites another; choose another --out",
        )


def check_not_current(path: Path) -> None:
    """Raise a :class:`ScenarioError` when ``path`` is the current folder (``--out ''`` or
    ``--out .``): results go into a folder of their own."""
    if path.resolve() == Path.cwd().resolve():
        raise ScenarioError(
            str(path) or ".", None, "is the current folder; name a new folder for --out"
        )


RESULT_MARKERS = ("metrics.json", "suite.json", "results.jsonl", "paper.json", "annotations.json")
"""Files that make a folder a run's, a suite's or a paper reproduction's results."""


def make_folder(path: Path, asked: Path | None = None) -> None:
    """``mkdir -p path``; a place where no folder can be made (under a file, in /proc, on a
    read-only disk, without permission) is a :class:`ScenarioError` naming the folder
    ``asked`` for (``path`` itself, or the output folder that ``path`` is to hold)."""
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise folder_error(exc, path if asked is None else asked) from None


def folder_error(exc: OSError, path: Path) -> OSError | ScenarioError:
    """The error to raise for an output folder that could not be made at ``path``."""
    if exc.errno in _NOT_HERE:
        why = (
            "a file stands in its way"
            if exc.errno in (errno.EEXIST, errno.ENOTDIR)
            else exc.strerror or str(exc)
        )
        return ScenarioError(str(path), None, f"cannot be made there ({why}); choose another --out")
    return OSError(exc.errno, exc.strerror, str(path))  # named by the folder asked for


def check_not_inside_results(path: Path) -> None:
    """Raise a :class:`ScenarioError` when ``path`` lies inside another result's folder: a
    folder of results holds those results alone."""
    for parent in path.absolute().parents:
        marker = next((name for name in RESULT_MARKERS if (parent / name).is_file()), None)
        if marker is not None:
            raise ScenarioError(
                str(path),
                None,
                f"is inside {parent}, which holds results of its own ({marker}); "
                "choose a folder outside it",
            )


def safe_name(label: str) -> str:
    """A file or folder name made of ``label`` (an episode's id, a scenario's name)."""
    return re.sub(r"[^\w.+=-]+", "_", label).strip("._")[:MAX_NAME] or "run"


def default_folder(name: str, parent: Path = Path("runs")) -> Path:
    """``parent/NAME-YYYYmmdd-HHMMSS``, the name made safe as a single folder name."""
    safe = re.sub(r"[^\w.+-]+", "_", name).strip("._") or "run"
    return parent / f"{safe[:MAX_NAME]}-{time.strftime('%Y%m%d-%H%M%S')}"


class StagedFolder:
    """A folder written under a hidden name, published under its final name when complete.

    Use as a context manager: write into :attr:`staging`; on a clean exit the folder is
    renamed to :attr:`final` (or, when ``numbered``, to the first of ``final``, ``final-2``,
    … that is free) and :attr:`path` says where it went. On an error or Ctrl-C the staging
    folder is removed: a failed run has no results.
    """

    def __init__(self, final: Path, *, numbered: bool = False) -> None:
        if not numbered:
            check_free(final)
        check_not_inside_results(final)
        self.final = final
        self._where = final.absolute()  # where it goes, even if a plug-in changes the folder
        self.numbered = numbered
        self.path: Path | None = None
        make_folder(self._where.parent, final)
        self._staging: Path | None = None

    @property
    def staging(self) -> Path:
        """The hidden folder to write into, made on first use (by ``with`` on entering)."""
        if self._staging is None:
            self._make_staging()
        assert self._staging is not None
        return self._staging

    def _make_staging(self) -> None:
        """Make the staging folder, its name kept before it exists, so that a Ctrl-C at any
        point from here on leaves nothing that ``__exit__`` does not remove."""
        prefix = f".{self.final.name[:MAX_NAME]}.partial-"
        for _ in range(100):
            self._staging = self._where.with_name(prefix + secrets.token_hex(4))
            try:
                os.mkdir(self._staging, 0o777 & ~umask())
                return
            except FileExistsError:
                self._staging = None  # another run's: never to be removed by this one
            except OSError as exc:  # named by the folder asked for, not the temporary one
                self._staging = None
                raise folder_error(exc, self.final) from None
        raise ScenarioError(str(self.final), None, "no free staging name beside it")

    def __enter__(self) -> StagedFolder:
        try:
            self.staging  # noqa: B018 (made now: from here on, an error or Ctrl-C removes it)
            return self
        except BaseException:
            self._remove()
            raise

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if exc_type is not None or interrupts.requested():
            self._remove()
            if exc_type is None:  # a Ctrl-C that Python swallowed: still no results
                raise KeyboardInterrupt
            return
        self.path = self._publish()

    def _remove(self) -> None:
        if self._staging is not None:
            shutil.rmtree(self._staging, ignore_errors=True)

    def _publish(self) -> Path:
        for n in range(1, 10_000):
            name = self.final.name if n == 1 else f"{self.final.name}-{n}"
            target = self._where.with_name(name)
            try:
                os.rename(self.staging, target)
                return self.final.with_name(name)
            except OSError as exc:
                if exc.errno not in _TAKEN and not (exc.errno == errno.ENOTDIR and target.exists()):
                    raise
                if not self.numbered:
                    raise ScenarioError(
                        str(self.final),
                        None,
                        "was taken by another run while this one ran; this run's outputs "
                        f"are kept in {self.staging}",
                    ) from None
        raise ScenarioError(str(self.final), None, "no free numbered name beside it")
