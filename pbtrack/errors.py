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


class PluginError(PbtrackError):
    """A user's plug-in failed during a run: names its scenario key and what went wrong."""

    def __init__(self, key: str, spec: str, problem: str) -> None:
        self.key, self.spec, self.problem = key, spec, problem
        self.source: str | None = None
        """The scenario that was running (set by the runner)."""
        super().__init__(f"{key}: {spec!r} failed during the run: {problem}")

    @classmethod
    def of(cls, key: str, spec: str, exc: BaseException) -> PluginError:
        """From the exception the plug-in raised."""
        return cls(key, spec, f"{type(exc).__name__}: {exc}")


class NotYetAvailableError(PbtrackError):
    """A feature the scenario asks for has not been built yet."""


class MissingExtraError(PbtrackError):
    """An optional dependency that the command asks for is not installed."""
