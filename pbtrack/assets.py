"""Where the bundled models (``urdf/``) and scenarios (``scenarios/``) live.

This is the only module that knows. A wheel carries both folders inside the package as
``pbtrack/_data/``; a source checkout (or an editable install) has them at the top of the
repository.
"""

from __future__ import annotations

from pathlib import Path

_PACKAGE_DIR = Path(__file__).resolve().parent


def _data_root() -> Path:
    installed = _PACKAGE_DIR / "_data"
    if (installed / "urdf").is_dir():
        return installed
    source_tree = _PACKAGE_DIR.parent
    if (source_tree / "urdf").is_dir():
        return source_tree
    raise FileNotFoundError(
        f"pbtrack's models are missing: neither {installed / 'urdf'} nor "
        f"{source_tree / 'urdf'} exists (a broken install?)"
    )


def urdf_dir() -> Path:
    """The folder of the bundled URDF models."""
    return _data_root() / "urdf"


def scenarios_dir() -> Path:
    """The folder of the bundled scenario files."""
    return _data_root() / "scenarios"


def urdf_path(name: str) -> Path:
    """Path of a bundled model, e.g. ``urdf_path("husky.urdf")``."""
    path = urdf_dir() / name
    if not path.is_file():
        raise FileNotFoundError(f"no bundled model {name!r} in {urdf_dir()}")
    return path


def bundled_scenarios() -> dict[str, Path]:
    """Bundled scenarios by name (path below ``scenarios/`` without ``.yaml``), sorted."""
    root = scenarios_dir()
    found = {
        path.relative_to(root).with_suffix("").as_posix(): path
        for path in root.rglob("*.yaml")
        if "suites" not in path.relative_to(root).parts
    }
    return dict(sorted(found.items()))
