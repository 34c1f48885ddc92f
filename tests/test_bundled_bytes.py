"""Every bundled scenario, cut to 6 s, gives the trajectory.csv and frames.csv bytes it gave
before the environment and the tracker were split (tests/data/bundled_6s_digests.json,
made by the commit before the split). A change that moves a trajectory on purpose says so
and updates the digests in the same commit: ``python tests/test_bundled_bytes.py --update``."""

import hashlib
import json
from pathlib import Path

import pytest

from pbtrack.assets import bundled_scenarios
from pbtrack.config.load import load_scenario
from pbtrack.output.files import write_columns_csv
from pbtrack.sim.runner import run_scenario

DIGESTS = json.loads((Path(__file__).parent / "data" / "bundled_6s_digests.json").read_text())


def test_the_digests_cover_every_bundled_scenario():
    assert set(DIGESTS) == set(bundled_scenarios())


def _digests(name, world, folder):
    result = run_scenario(load_scenario(name, {"world.duration": 6.0}), world)
    write_columns_csv(folder / "trajectory.csv", result.trajectory)
    got = {"trajectory": hashlib.sha256((folder / "trajectory.csv").read_bytes()).hexdigest()}
    if result.frames is not None:
        write_columns_csv(folder / "frames.csv", result.frames)
        got["frames"] = hashlib.sha256((folder / "frames.csv").read_bytes()).hexdigest()
    return got


@pytest.mark.parametrize("name", sorted(DIGESTS))
def test_a_bundled_scenario_gives_the_same_bytes(name, world, tmp_path):
    assert _digests(name, world, tmp_path) == DIGESTS[name]


if __name__ == "__main__":  # --update: rewrite the digests (say why in the commit)
    import sys
    import tempfile

    from pbtrack.world import World

    if sys.argv[1:] != ["--update"]:
        sys.exit("usage: python tests/test_bundled_bytes.py --update")
    with World() as world, tempfile.TemporaryDirectory() as folder:
        new = {name: _digests(name, world, Path(folder)) for name in sorted(bundled_scenarios())}
    for name in new:
        if new[name] != DIGESTS.get(name):
            print("changed:", name)
    path = Path(__file__).parent / "data" / "bundled_6s_digests.json"
    path.write_text(json.dumps(new, indent=1, sort_keys=True) + "\n")
