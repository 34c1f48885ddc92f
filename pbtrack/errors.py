"""The project's error types. Library code raises them; only the CLI turns them into exit codes."""

from __future__ import annotations


class PbtrackError(Exception):
    """Base class of pbtrack's own errors."""


class ScenarioError(PbtrackError, ValueError):
    """A scenario file or override is wrong: names the file, the dotted key and the problem."""

    def __init__(self, source: str, key: str | None, problem: str) -> None:
        self.source = source
        self.key = key
        self.problem = problem
        where = f"{source}: {key}" if key else source
        super().__init__(f"{where}: {problem}")


class NotYetAvailableError(PbtrackError):
    """A feature the scenario asks for has not been built yet."""


class MissingExtraError(PbtrackError):
    """An optional dependency that the command asks for is not installed."""
