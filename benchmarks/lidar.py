"""Cost of one lidar scan (rayTestBatch plus the obstacle model) at 90, 360 and 1080 rays,
on one thread and on all cores, in the corridor scenario's world, and the circle-fit error
there.

Run: ``python benchmarks/lidar.py [--scans 200]``. Not part of the test suite.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np

from pbtrack.perception.obstacles import circles_from_points
from pbtrack.resolve import load_scenario
from pbtrack.sensors.lidar import Lidar, set_ray_threads
from pbtrack.world import World


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--scans", type=int, default=200)
    args = parser.parse_args()
    print(
        "| rays | threads | rayTestBatch + noise [ms] | clustering and circle fits [ms] | "
        "centre error [cm] median / max | radius error [cm] median / max |"
    )
    print("|---|---|---|---|---|---|")
    with World() as world:
        for rays, threads in ((r, t) for r in (90, 360, 1080) for t in (1, 0)):
            set_ray_threads(threads)
            scenario = load_scenario("obstacles/corridor", {"lidar.rays": rays})
            world.build(scenario)
            lidar = Lidar(world, scenario.lidar, np.random.default_rng(0))
            scan_ms, fit_ms, centre_err, radius_err = [], [], [], []
            for k in range(args.scans):
                x = 1.0 + 20.0 * k / args.scans  # along the corridor's middle
                world.set_robot_pose(x, -1.0, 0.0)
                t0 = time.perf_counter()
                scan = lidar.scan()
                t1 = time.perf_counter()
                circles = circles_from_points(scan.points(), tuple(scan.origin))
                t2 = time.perf_counter()
                scan_ms.append((t1 - t0) * 1e3)
                fit_ms.append((t2 - t1) * 1e3)
                for o in scenario.obstacles:
                    if math.hypot(o.x - x, o.y + 1.0) > 6.0:
                        continue
                    near = [c for c in circles if math.hypot(c.x - o.x, c.y - o.y) < o.radius + 0.5]
                    if near:
                        c = min(near, key=lambda c: math.hypot(c.x - o.x, c.y - o.y))
                        centre_err.append(100 * math.hypot(c.x - o.x, c.y - o.y))
                        radius_err.append(100 * abs(c.radius - o.radius))
            print(
                f"| {rays} | {threads or 'all'} | {statistics.median(scan_ms):.3f} | "
                f"{statistics.median(fit_ms):.3f} | "
                f"{statistics.median(centre_err):.1f} / {max(centre_err):.1f} | "
                f"{statistics.median(radius_err):.1f} / {max(radius_err):.1f} |"
            )


if __name__ == "__main__":
    main()
