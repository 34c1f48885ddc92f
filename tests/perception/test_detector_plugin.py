"""A user's detector, named in the scenario, in `pbtrack run` and in `pbtrack eval` workers."""

import json
import math
import os
import subprocess
import sys
import sysconfig
from pathlib import Path

import numpy as np
import pytest

import pbtrack
from pbtrack.perception.blob import HsvThresholds, detect_blobs
from pbtrack.perception.detector import ScenarioDetector, _as_blob

pytestmark = pytest.mark.slow  # end-to-end runs; `pytest -m 'not slow'` skips them

EXAMPLES = Path(__file__).parents[2] / "examples"
PLUGIN = ["--set", "perception.detector=red_threshold:make"]


def _pbtrack(*args, cwd=None):
    env = dict(os.environ, PYTHONPATH=str(EXAMPLES))
    return subprocess.run(
        [sys.executable, "-m", "pbtrack", *args],
        capture_output=True,
        text=True,
        env=env,
        cwd=cwd,
        timeout=300,
        check=False,
    )


def _bias_angle(bias_px):
    """The LOS error of a centre moved ``bias_px`` across the image's middle [°]."""
    scenario = pbtrack.load_scenario("chase_vision")
    fx = 0.5 * scenario.camera.width / math.tan(0.5 * scenario.camera.hfov)
    return math.degrees(math.atan(bias_px / fx))


def test_a_biased_plugin_shows_its_bias_as_los_error_in_a_run(tmp_path):
    errors = {}
    for bias in (0, 3):
        out = tmp_path / f"bias{bias}"
        options = f"perception.detector_options={{bias: {bias}}}"
        done = _pbtrack(
            "run", "chase_vision", *PLUGIN, "--set", options,
            "--set", "world.duration=10", "--out", str(out),
        )  # fmt: skip
        assert done.returncode == 0, done.stderr
        metrics = json.loads((out / "metrics.json").read_text())
        assert metrics["detection_rate"] == 1.0
        errors[bias] = metrics["los_rmse_in_view_deg"]
    assert errors[0] < 0.05  # as good as pbtrack's own (0.012°)
    assert errors[3] == pytest.approx(_bias_angle(3), rel=0.05)  # 0.61° against 0.62°


def test_the_plugin_runs_in_eval_workers(tmp_path):
    suite = tmp_path / "suite.yaml"
    suite.write_text(
        "seeds: 2\n"
        "set: {world.duration: 3.0, perception.detector: 'red_threshold:make',"
        " perception.detector_options: {bias: 3}}\n"
        "blocks:\n  - {name: biased, base: chase_vision}\n"
    )
    out = tmp_path / "out"
    done = _pbtrack("eval", str(suite), "--workers", "2", "--out", str(out))
    assert done.returncode == 0, done.stderr
    records = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    assert len(records) == 2 and all(r["status"] == "ok" for r in records)
    for record in records:
        assert record["metrics"]["los_rmse_in_view_deg"] == pytest.approx(_bias_angle(3), rel=0.1)


@pytest.mark.parametrize(
    ("spec", "words"),
    [
        ("no_such_module:make", "cannot import 'no_such_module'"),
        ("red_threshold:nothing", "no callable 'nothing'"),
        ("red_threshold:RedThreshold.detect", "no callable"),
        ("math:floor", "failed"),
        ("sentinel", "unknown detector"),
        ("a:b:c", "is not 'module:attribute'"),
    ],
)
def test_a_broken_plugin_is_one_line_when_the_scenario_loads(tmp_path, spec, words):
    done = _pbtrack("validate", "chase_vision", "--set", f"perception.detector={spec}")
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "perception.detector" in done.stderr
    assert words in done.stderr and "Traceback" not in done.stderr


def test_a_plugin_without_detect_is_refused(tmp_path):
    (tmp_path / "nodetect.py").write_text("def make():\n    return object()\n")
    nodetect = "perception.detector=nodetect:make"
    env = dict(os.environ, PYTHONPATH=str(tmp_path))
    done = subprocess.run(
        [sys.executable, "-m", "pbtrack", "validate", "chase_vision", "--set", nodetect],
        capture_output=True, text=True, env=env, check=False,
    )  # fmt: skip
    assert done.returncode == 2 and "without a detect() method" in done.stderr


def test_pbtracks_own_detector_goes_through_the_registry_unchanged():
    scenario = pbtrack.load_scenario("chase_vision")
    p, fx = scenario.perception, 277.0
    rng = np.random.default_rng(0)
    image = rng.integers(0, 60, (60, 80, 3), dtype=np.uint8)
    image[20:30, 30:41] = (230, 20, 20)  # a red blob
    depth = np.full((60, 80), 5.0, np.float32)
    color = scenario.goal.color
    thresholds = HsvThresholds.for_color(color, p.hue_tolerance, p.min_saturation, p.min_value)
    direct = detect_blobs(
        image, thresholds, p.min_area, (35.0, 25.0), 6.0, depth, fx * scenario.goal.radius
    )
    registered = ScenarioDetector(scenario, fx).detect(image, depth, (35.0, 25.0, 6.0))
    assert [(b.u, b.v, b.area, b.confidence) for b in registered] == [
        (b.u, b.v, b.area, b.confidence) for b in direct
    ]


def test_a_contract_item_becomes_the_pixels_of_its_disc():
    blob = _as_blob(pbtrack.Detection(u=10.0, v=5.0, radius=2.0, score=0.5), (20, 30, 3))
    assert (blob.u, blob.v, blob.confidence) == (10.0, 5.0, 0.5)
    assert blob.area == 13  # the lattice points within 2 px of the centre
    assert blob.bbox == (8, 3, 5, 5)
    edge = _as_blob(pbtrack.Detection(u=-3.0, v=0.0, radius=1.0, score=1.0), (20, 30, 3))
    assert edge.area == 1 and (int(edge.cols[0]), int(edge.rows[0])) == (0, 0)


def test_an_unknown_option_of_hsv_blob_names_its_key():
    with pytest.raises(pbtrack.ScenarioError, match=r"detector_options\.x: unknown option"):
        pbtrack.load_scenario("chase_vision", {"perception.detector_options": {"x": 1}})


REGISTERING_SCRIPT = """\
import sys

import pbtrack
import pbtrack.cli
from red_threshold import RedThreshold


class Shifted(RedThreshold):  # defined here, in __main__: the workers import it from here
    pass


pbtrack.register("detector", "shifted", Shifted)

if __name__ == "__main__":
    sys.exit(pbtrack.cli.main(sys.argv[1:]))
"""


def _suite(tmp_path, detector):
    suite = tmp_path / "suite.yaml"
    suite.write_text(
        "seeds: 2\n"
        f"set: {{world.duration: 3.0, perception.detector: {detector},"
        " perception.detector_options: {bias: 3}}\n"
        "blocks:\n  - {name: biased, base: chase_vision}\n"
    )
    return suite


def _check_by_name(call, name, tmp_path):
    """``call(*args)`` runs pbtrack's command line: the detector ``name`` runs in `pbtrack
    run` and in `pbtrack eval --workers 2`, its LOS error its 3 px bias."""
    run = call(
        "run", "chase_vision", "--set", f"perception.detector={name}",
        "--set", "perception.detector_options={bias: 3}", "--set", "world.duration=3",
        "--out", str(tmp_path / "run"),
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    metrics = json.loads((tmp_path / "run" / "metrics.json").read_text())
    assert metrics["los_rmse_in_view_deg"] == pytest.approx(_bias_angle(3), rel=0.1)
    out = tmp_path / "eval"
    done = call("eval", str(_suite(tmp_path, name)), "--workers", "2", "--out", str(out))
    assert done.returncode == 0, done.stderr
    records = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    assert len(records) == 2 and all(r["status"] == "ok" for r in records), records
    for record in records:
        assert record["metrics"]["los_rmse_in_view_deg"] == pytest.approx(_bias_angle(3), rel=0.1)


def test_a_detector_registered_in_process_runs_by_name_in_run_and_in_eval_workers(tmp_path):
    script = tmp_path / "with_shifted.py"
    script.write_text(REGISTERING_SCRIPT)
    env = dict(os.environ, PYTHONPATH=str(EXAMPLES))

    def call(*args):
        return subprocess.run([sys.executable, str(script), *args], capture_output=True,
                              text=True, env=env, timeout=300, check=False)  # fmt: skip

    _check_by_name(call, "shifted", tmp_path)


PACKAGE_TOML = """\
[build-system]
requires = ["hatchling"]
build-backend = "hatchling.build"

[project]
name = "pbtrack-redplug"
version = "0.1"

[project.entry-points."pbtrack.detectors"]
red_plug = "pbtrack_redplug:RedPlug"
"""


def test_a_detector_installed_as_an_entry_point_package_runs_by_name(tmp_path):
    """A plug-in package installed with pip into a fresh venv (which sees this one's
    packages, pbtrack among them), found by its entry point in `run` and `eval` workers."""
    package = tmp_path / "redplug"
    (package / "pbtrack_redplug").mkdir(parents=True)
    (package / "pyproject.toml").write_text(PACKAGE_TOML)
    source = (EXAMPLES / "red_threshold.py").read_text()
    (package / "pbtrack_redplug" / "__init__.py").write_text(source + "\nRedPlug = RedThreshold\n")
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    python = venv / "bin" / "python"
    site_dir = subprocess.run(
        [python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        capture_output=True, text=True, check=True,
    ).stdout.strip()  # fmt: skip
    ours = sysconfig.get_paths()["purelib"]
    Path(site_dir, "outer.pth").write_text(f"import site; site.addsitedir({ours!r})\n")
    home = tmp_path / "home"  # pip asks rustc its version, and rustup writes in the home
    home.mkdir()
    installed = subprocess.run(
        [sys.executable, "-m", "pip", "--python", str(python), "install", "--quiet",
         "--no-deps", "--no-build-isolation", "--no-index", "--no-cache-dir", str(package)],
        capture_output=True, text=True, check=False, timeout=300,
        env=dict(os.environ, HOME=str(home), PIP_DISABLE_PIP_VERSION_CHECK="1"),
    )  # fmt: skip
    assert installed.returncode == 0, installed.stderr
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}

    def call(*args):
        return subprocess.run([python, "-m", "pbtrack", *args], capture_output=True, text=True,
                              env=env, cwd=tmp_path, timeout=300, check=False)  # fmt: skip

    _check_by_name(call, "red_plug", tmp_path)
