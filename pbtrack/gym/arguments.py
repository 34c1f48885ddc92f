"""The Gymnasium environment's arguments, checked: a wrong one is a ValueError naming it."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from pydantic import TypeAdapter, ValidationError

from pbtrack.config.draws import Choice, Law, Uniform
from pbtrack.config.schema import Scenario

REWARDS = ("capture", "follow")
RENDER_MODES = ("rgb_array",)
RENDER_VIEWS = ("topdown", "onboard")
STARTS = ("drawn", "scenario")
FIXED_KEYS = (
    "world.duration", "world.control_hz", "camera.width", "camera.height", "camera.far",
    "camera.tilt_rate", "camera.pan_rate", "perception.mode", "robot.max_speed",
    "robot.max_yaw_rate", "lidar.rays", "lidar.range", "world.escape_range",
)  # fmt: skip
"""What the spaces and the horizon are made of: an episode's overrides may not change them."""
SPACES_ARE_FIXED = "the spaces and the horizon are the environment's (make another one)"


def check_arguments(
    reward: object,
    follow_distance: object,
    render_mode: object,
    render_view: object,
    flags: Mapping[str, object],
) -> None:
    """The environment's arguments, each checked; a wrong one is a ValueError naming it."""
    if not callable(reward) and reward not in REWARDS:
        raise ValueError(
            f"reward must be one of {', '.join(REWARDS)} or a callable, got {reward!r}"
        )
    if render_mode not in (None, *RENDER_MODES):
        raise ValueError(f"render_mode must be 'rgb_array' or None, got {render_mode!r}")
    if render_view not in RENDER_VIEWS:
        raise ValueError(f"render_view must be topdown or onboard, got {render_view!r}")
    distance = follow_distance
    if isinstance(distance, bool) or not isinstance(distance, int | float):
        raise ValueError(f"follow_distance must be a number of metres, got {distance!r}")
    if not (math.isfinite(distance) and distance > 0):
        raise ValueError(f"follow_distance must be positive and finite, got {distance!r}")
    for name, value in flags.items():
        if not isinstance(value, bool):
            raise ValueError(f"{name} must be True or False, got {value!r}")


def check_starts(starts: object) -> str | dict[str, Uniform | Choice]:
    """``starts`` as the environment keeps it; a wrong one is a ValueError naming it."""
    if isinstance(starts, str):
        if starts not in STARTS:
            raise ValueError(f"starts must be drawn, scenario or ranges, got {starts!r}")
        return starts
    if not isinstance(starts, Mapping) or not all(isinstance(k, str) for k in starts):
        raise ValueError(f"starts must be drawn, scenario or ranges by dotted key, got {starts!r}")
    laws: dict[str, Uniform | Choice] = {}
    for key, law in starts.items():
        try:
            laws[key] = _LAW.validate_python(law)
        except ValidationError as exc:
            error = exc.errors()[0]
            where = ".".join(str(part) for part in error["loc"][1:])  # past the law's tag
            why = f"{where}: {error['msg']}" if where else error["msg"]
            raise ValueError(f"starts[{key!r}]: {why} (got {law!r})") from None
    return laws


_LAW: TypeAdapter[Uniform | Choice] = TypeAdapter(Law)


def episode_overrides(options: Mapping[str, Any] | None) -> dict[str, Any]:
    """``reset``'s ``options``: only ``overrides``, a mapping of dotted keys."""
    if options is None:
        return {}
    if not isinstance(options, Mapping) or set(options) - {"overrides"}:
        raise ValueError(f"reset options may hold only 'overrides', got {options!r}")
    overrides = options.get("overrides", {})
    if not isinstance(overrides, Mapping) or not all(isinstance(k, str) for k in overrides):
        raise ValueError(f"reset options' overrides must map dotted keys, got {overrides!r}")
    if "seed" in overrides:
        raise ValueError("reset options may not set seed: it is reset's own argument")
    return dict(overrides)


def check_overrides(overrides: object) -> None:
    """The environment's ``overrides``: a mapping of dotted keys, or ``--set``'s strings."""
    listed = isinstance(overrides, list | tuple) and all(isinstance(t, str) for t in overrides)
    if overrides is not None and not isinstance(overrides, Mapping) and not listed:
        raise ValueError(
            "overrides must map dotted keys to values ({'camera.width': 84}) or be a list "
            f"of KEY=VALUE strings, got {overrides!r}"
        )


def as_strings(overrides: Mapping[str, Any]) -> list[str]:
    """Overrides by key as ``--set``'s strings (a value as YAML reads it back)."""
    import yaml

    def text(value: Any) -> str:  # a lone scalar ends its document with "..."
        return yaml.safe_dump(value, default_flow_style=True).removesuffix("...\n").strip()

    return [f"{k}={text(v)}" for k, v in overrides.items()]


def fixed_values(scenario: Scenario) -> dict[str, Any]:
    """The values of ``FIXED_KEYS`` in ``scenario``, and whether it has obstacles."""
    values: dict[str, Any] = {}
    for key in FIXED_KEYS:
        section, name = key.split(".")
        values[key] = getattr(getattr(scenario, section), name)
    values["obstacles"] = scenario.has_obstacles
    return values


def unless_set(
    overrides: Mapping[str, Any] | tuple[str, ...], key: str, value: Any
) -> Mapping[str, Any] | tuple[str, ...] | None:
    """``overrides`` with ``key`` set to ``value``; None where they set it themselves."""
    if isinstance(overrides, Mapping):
        return None if key in overrides else {**overrides, key: value}
    if any(text.split("=")[0].strip() == key for text in overrides):
        return None
    return (*overrides, *as_strings({key: value}))


def check_drawn(starts: str | Mapping[str, Any], scenario: Scenario) -> None:
    """The keys a reset draws (``starts``' ranges, or the scenario's ``per_seed``) may not
    be those that make the spaces or the horizon."""
    drawn = scenario.per_seed if starts == "drawn" else {} if isinstance(starts, str) else starts
    if fixed := [key for key in drawn if key in FIXED_KEYS]:
        raise ValueError(f"starts may not draw {', '.join(fixed)}: {SPACES_ARE_FIXED}")
