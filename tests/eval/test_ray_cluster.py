"""`pbtrack eval --address` on a Ray cluster that was started elsewhere, with token
authentication (Ray 2.61's default for every cluster): the driver brings the token as Ray
looks for it, sends the user's plug-ins (the cluster's workers cannot import them by
themselves), and says in one line, before anything is written, when the token is missing or
wrong. The cluster listens on 127.0.0.1 only, keeps its token in a temporary folder, and is
stopped (only it, by its process group) at the end."""

import json
import math
import os
import secrets
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

import pbtrack

ray = pytest.importorskip("ray", reason="Ray cannot be installed on this platform")
if not hasattr(ray.exceptions, "AuthenticationError"):
    pytest.skip("this Ray has no token authentication (before 2.52)", allow_module_level=True)

pytestmark = pytest.mark.slow  # end-to-end runs; `pytest -m 'not slow'` skips them
ROOT = Path(__file__).parents[2]
LOOPBACK = {"RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER": "0"}  # Ray's switch for 127.0.0.1 only


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _clean_env(home: Path, **extra: str) -> dict[str, str]:
    """This process's environment, less what would point Ray elsewhere, with an empty home
    and Ray on loopback (a driver of a cluster on 127.0.0.1 needs it too)."""
    drop = ("PYTHONPATH", "RAY_ADDRESS", "RAY_AUTH_TOKEN", "RAY_AUTH_TOKEN_PATH", "RAY_AUTH_MODE")
    env = {k: v for k, v in os.environ.items() if k not in drop}
    return {**env, **LOOPBACK, "HOME": str(home), **extra}


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A one-node Ray cluster with a token of its own, started in a folder that holds no
    plug-in: (address, token file)."""
    root = tmp_path_factory.mktemp("cluster")
    token = root / "auth_token"
    token.write_text(secrets.token_hex(32))
    token.chmod(0o600)
    home = root / "home"
    home.mkdir()
    port = _free_port()
    env = _clean_env(home, RAY_AUTH_MODE="token", RAY_AUTH_TOKEN_PATH=str(token))
    head = subprocess.Popen(
        [
            str(Path(sys.executable).parent / "ray"), "start", "--head", "--block",
            "--port", str(port), "--node-ip-address=127.0.0.1", "--num-cpus", "2",
            "--disable-usage-stats", "--include-dashboard=false",
        ],
        cwd=root, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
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
    yield f"127.0.0.1:{port}", token
    os.killpg(head.pid, signal.SIGTERM)  # its own session: the head and what it started
    try:
        head.wait(2)
    except subprocess.TimeoutExpired:  # Ray takes half a minute to wind down on its own
        os.killpg(head.pid, signal.SIGKILL)
        head.wait(10)
    assert list(home.iterdir()) == []


def _eval(tmp_path, suite, *args, token=None, paths=()):
    """``pbtrack eval SUITE --executor ray`` in a fresh process with an empty home, the
    token (if any) named by RAY_AUTH_TOKEN_PATH, and ``paths`` on its PYTHONPATH alone."""
    driver, home = tmp_path / "driver", tmp_path / "home"
    driver.mkdir(exist_ok=True)
    home.mkdir(exist_ok=True)
    extra = {"RAY_AUTH_TOKEN_PATH": str(token)} if token else {}
    if paths:
        extra["PYTHONPATH"] = os.pathsep.join(map(str, paths))
    env = _clean_env(home, **extra)
    if "--address" not in args:  # a local Ray: pbtrack keeps it on loopback by itself
        del env[next(iter(LOOPBACK))]
    done = subprocess.run(
        [
            sys.executable, "-m", "pbtrack", "eval", str(suite), "--executor", "ray",
            "--out", str(tmp_path / "out"), *args,
        ],
        cwd=driver, env=env, capture_output=True, text=True, timeout=300,
        check=False,
    )  # fmt: skip
    assert list(home.iterdir()) == [], "pbtrack wrote into the user's home"
    return done


def _records(out):
    return [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]


def test_a_token_cluster_gives_the_local_pools_metrics(cluster, tmp_path):
    """Ray's executor (the same tasks as a local Ray's) gives the process pool's metrics,
    episode for episode."""
    address, token = cluster
    suite = tmp_path / "small.yaml"  # smoke's four cells, one seed, two seconds
    suite.write_text(
        "seeds: 1\n"
        "set: {world.duration: 2.0, goal.x: 4.0, goal.y: 2.0, goal.motion.speed: 0.25}\n"
        "blocks:\n  - name: chase\n    base: chase_vision\n    factors:\n"
        "      perception.mode: [oracle, vision]\n      guidance.N: [2.0, 3.0]\n"
    )
    done = _eval(tmp_path, suite, "--address", address, token=token)
    assert done.returncode == 0, done.stderr
    pool = tmp_path / "pool"
    local = subprocess.run(
        [sys.executable, "-m", "pbtrack", "eval", str(suite), "--out", str(pool)],
        capture_output=True, text=True, timeout=300, check=False,
    )  # fmt: skip
    assert local.returncode == 0, local.stderr
    on_ray = {r["id"]: r["metrics"] for r in _records(tmp_path / "out")}
    assert len(on_ray) == 4
    assert on_ray == {r["id"]: r["metrics"] for r in _records(pool)}


@pytest.mark.parametrize("token", ["none", "wrong", "unreadable"])
def test_a_missing_or_wrong_token_is_one_line_and_no_folder(cluster, tmp_path, token):
    address, _ = cluster
    named = {"none": None, "wrong": tmp_path / "wrong", "unreadable": tmp_path / "absent"}[token]
    if token == "wrong":
        named.write_text(secrets.token_hex(32))
    done = _eval(tmp_path, "smoke", "--address", address, token=named)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("pbtrack: --address: "), done.stderr
    assert "ray get-auth-token" in lines[0] and "RAY_AUTH_TOKEN_PATH" in lines[0]
    assert not (tmp_path / "out").exists()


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


def _check_plugged(tmp_path, done):
    assert done.returncode == 0, done.stderr
    records = _records(tmp_path / "out")
    assert [r["status"] for r in records] == ["ok", "ok"], [r.get("error") for r in records]
    scenario = pbtrack.load_scenario("chase_vision")
    fx = 0.5 * scenario.camera.width / math.tan(0.5 * scenario.camera.hfov)
    bias = math.degrees(math.atan(3 / fx))  # the detector's 3 px, as an angle
    for record in records:
        assert record["metrics"]["los_rmse_in_view_deg"] == pytest.approx(bias, rel=0.1)


PLUGINS = (ROOT / "examples", ROOT / "tests")


def test_a_cluster_gets_the_users_detector_law_and_motion(cluster, tmp_path):
    address, token = cluster
    done = _eval(
        tmp_path, _plugged_suite(tmp_path), "--address", address, token=token, paths=PLUGINS
    )
    _check_plugged(tmp_path, done)


def test_a_local_ray_of_its_own_beside_a_running_cluster_imports_them_too(cluster, tmp_path):
    """Without --address, a Ray of its own (not the cluster `ray start` left), whose workers
    import the plug-ins as the driver does, with a token of its own that is written nowhere."""
    suite = _plugged_suite(tmp_path)
    _check_plugged(tmp_path, _eval(tmp_path, suite, "--workers", "2", paths=PLUGINS))
