"""Scenario configuration: the schema, and loading with validation and overrides."""

from pbtrack.config.load import load_scenario, resolve_scenario_path
from pbtrack.config.schema import Scenario

__all__ = ["Scenario", "load_scenario", "resolve_scenario_path"]
