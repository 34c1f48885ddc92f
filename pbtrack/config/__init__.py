"""Scenario configuration: the schema and its validation, with overrides. A leaf: it imports
nothing of pbtrack's above the base modules; :mod:`pbtrack.resolve` makes a validated
scenario ready to run."""

from pbtrack.config.load import resolve_scenario_path
from pbtrack.config.schema import Scenario

__all__ = ["Scenario", "resolve_scenario_path"]
