"""Plug-ins on a Ray cluster that was started elsewhere: its workers cannot import the
user's modules by themselves, so `pbtrack eval --address` sends them."""

import json
import math
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

import pbtrack

ray = pytest.importorskip("ray", reason="Ray cannot be installed on this platform")
ROOT = Path(__file__).parents[2]


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def cluster(tmp_path):
    """A one-node Ray cluster, started in a folder that holds no plug-in, with no
    PYTHONPATH; stopped (only it) at the end."""
    port, home = _free_port(), tmp_path / "cluster"
    home.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "RAY_ADDRESS")}
    head = subprocess.Popen(
        [
            str(Path(sys.executable).parent / "ray"), "start", "--head", "--block",
            "--port", str(port), "--num-cpus", "2", "--disable-usage-stats",
            "--include-dashboard=false",
        ],
        cwd=home, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        start_new_session=True,
    )  # fmt: skip
    deadline = time.monotonic() + 60
    while head.poll() is None and time.monotonic() < deadline:
        try:
            socket.create_connection(("127.0.0.1", port), timeout=1).close()
            break
        except OSError:
            time.sleep(0.2)
    assert head.poll() is None, "ray start --head failed"
    yield f"127.0.0.1:{port}"
    head.terminate()
    try:
        head.wait(60)
    except subprocess.TimeoutExpired:
        head.kill()


def _plugged_suite(tmp_path):
    suite = tmp_path / "suite.yaml"
    suite.write_text(
        "seeds: 2\n"
        "set: {world.duration: 5.0, perception.detector: 'red_threshold:make',"
        " perception.detector_options: {bias: 3}, guidance.law: 'user_law:make',"
        " goal.motion: {type: 'figure_eight:make', size: 4}}\n"
        "blocks:\n  - {name: plugged, base: chase_vision}\n"
    )
    return suite


def _eval(tmp_path, *args):
    """``pbtrack eval`` with the plug-ins on the driver's PYTHONPATH alone."""
    driver = tmp_path / "driver"
    driver.mkdir()
    paths = os.pathsep.join([str(ROOT / "examples"), str(ROOT / "tests")])
    done = subprocess.run(
        [
            sys.executable, "-m", "pbtrack", "eval", str(_plugged_suite(tmp_path)),
            "--executor", "ray", "--out", str(tmp_path / "out"), *args,
        ],
        cwd=driver, env=dict(os.environ, PYTHONPATH=paths), capture_output=True, text=True,
        timeout=300, check=False,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    lines = (tmp_path / "out" / "results.jsonl").read_text().splitlines()
    records = [json.loads(line) for line in lines]
    assert [r["status"] for r in records] == ["ok", "ok"], [r.get("error") for r in records]
    scenario = pbtrack.load_scenario("chase_vision")
    fx = 0.5 * scenario.camera.width / math.tan(0.5 * scenario.camera.hfov)
    bias = math.degrees(math.atan(3 / fx))  # the detector's 3 px, as an angle
    for record in records:
        assert record["metrics"]["los_rmse_deg"] == pytest.approx(bias, rel=0.1)


def test_a_cluster_gets_the_users_detector_law_and_motion(cluster, tmp_path):
    _eval(tmp_path, "--address", cluster)


def test_a_local_ray_of_its_own_beside_a_running_cluster_imports_them_too(cluster, tmp_path):
    """Without --address, a Ray of its own (not the cluster `ray start` left), whose workers
    import the plug-ins as the driver does."""
    _eval(tmp_path, "--workers", "2")
