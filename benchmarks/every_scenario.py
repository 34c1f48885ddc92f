"""Every bundled scenario on both bases, to the end: the sweep too long for the tests.

Run: ``python benchmarks/every_scenario.py`` (about a minute here). Each scenario runs as
written and with the other base (``robot.actuation`` kinematic and dynamic); a line each,
with its end, capture time, collisions and wall time; exit status 1 when a run does not
catch its goal or touches an obstacle. Not part of the tests: they run every oracle
scenario on the kinematic base and every vision scenario as written (on the dynamic base),
and the obstacle scenarios in both extreme configurations.
"""

from __future__ import annotations

import sys
import time

from pbtrack.assets import bundled_scenarios
from pbtrack.resolve import load_scenario
from pbtrack.sim.runner import run_scenario
from pbtrack.world import World


def main() -> int:
    failed = 0
    with World() as world:
        for name in bundled_scenarios():
            for actuation in ("kinematic", "dynamic"):
                scenario = load_scenario(name, {"robot.actuation": actuation})
                started = time.perf_counter()
                m = run_scenario(scenario, world).metrics
                ok = m["captured"] and m["collisions"] == 0
                failed += not ok
                capture = f"{m['capture_time']:.2f} s" if m["capture_time"] else "—"
                print(
                    f"{'ok ' if ok else 'BAD'} {name:28s} {actuation:9s} "
                    f"{scenario.perception.mode:6s} {m['end_reason']:9s} {capture:>9s} "
                    f"{m['collisions']} collisions  {time.perf_counter() - started:5.1f} s wall"
                )
    print(f"{failed} of {2 * len(bundled_scenarios())} runs did not catch cleanly")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
