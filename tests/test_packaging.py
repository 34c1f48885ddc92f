"""A non-editable install carries the models and scenarios; one module resolves their paths."""

import os
import subprocess
import sys
import zipfile
from pathlib import Path

from pbtrack.assets import bundled_scenarios, scenarios_dir, urdf_dir, urdf_path


def test_assets_resolve():
    assert urdf_path("husky.urdf").is_file()
    assert (scenarios_dir() / "paper" / "ex1_stationary.yaml").is_file()
    assert "paper/ex1_stationary" in bundled_scenarios()
    assert urdf_dir().name == "urdf"


def test_the_wheel_carries_urdf_and_scenarios(tmp_path):
    root = Path(__file__).resolve().parents[1]  # the repository these tests belong to
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-q",
            "-w",
            str(tmp_path),
            str(root),
        ],
        check=True,
        capture_output=True,
        env={**os.environ, "HOME": str(tmp_path)},  # pip asks rustc its version: rustup writes home
    )
    (wheel,) = tmp_path.glob("pbtrack-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    assert "pbtrack/_data/urdf/husky.urdf" in names
    assert "pbtrack/_data/urdf/obstacles/cylinder.urdf" in names
    assert "pbtrack/_data/scenarios/paper/ex1_stationary.yaml" in names
    assert "pbtrack/assets.py" in names
