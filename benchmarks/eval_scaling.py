"""How `pbtrack eval` scales with workers, and whether a worker's memory grows.

Run: ``python benchmarks/eval_scaling.py [--memory-episodes 200] [--no-ray]``.

- **Speed**: the suite ``benchmarks/suites/scaling.yaml`` (96 short episodes, half under
  vision) run end to end, worker start-up included, at 1 and 2 workers, on the local pool
  and on a local Ray. Prints episodes per minute and the speed-up.
- **Memory**: one worker process runs episodes back to back, as a pool worker does (one
  world, rebuilt for each), cycling through a vision chase, a dynamic chase, and random
  obstacle fields (new obstacles every episode) under both perception modes. Prints the
  resident memory after the 10th episode and after the last, and the growth between.

Writes ``eval_scaling.json``.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from pbtrack.output.files import write_json

HERE = Path(__file__).resolve().parent
SUITE = HERE / "suites" / "scaling.yaml"

MEMORY_CHILD = """
import json, sys
from pbtrack.eval.episode import run_episode

def rss_mb():
    for line in open("/proc/self/status"):
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0

KINDS = [
    ("chase_vision", {"world.duration": 5.0}),
    ("chase_vision", {"world.duration": 10.0, "perception.mode": "oracle"}),
    ("clutter_random", {"world.duration": 10.0, "robot.actuation": "kinematic",
                        "perception.mode": "oracle"}),
    ("clutter_random", {"world.duration": 4.0}),
]
n = int(sys.argv[1])
samples = []
for i in range(n):
    base, overrides = KINDS[i % len(KINDS)]
    record = run_episode({"id": str(i), "block": "m", "cell": {}, "base": base,
                          "overrides": overrides, "seed": i})
    assert record["status"] == "ok", record.get("error")
    samples.append(rss_mb())
print(json.dumps(samples))
"""


def timed_eval(workers: int, executor: str) -> float:
    with tempfile.TemporaryDirectory() as out:
        command = [
            sys.executable,
            "-m",
            "pbtrack",
            "eval",
            str(SUITE),
            "--out",
            out,
            "--workers",
            str(workers),
            "--executor",
            executor,
        ]
        start = time.perf_counter()
        subprocess.run(command, check=True, capture_output=True, text=True)
        return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--memory-episodes", type=int, default=200)
    parser.add_argument("--no-ray", action="store_true", help="skip the Ray measurements")
    parser.add_argument("--out", default="eval_scaling.json")
    args = parser.parse_args()
    from pbtrack.eval.suite import load_suite

    episodes = len(load_suite(str(SUITE)).episodes)
    report: dict[str, object] = {"episodes": episodes, "speed": {}}
    executors = ["local"] + ([] if args.no_ray else ["ray"])
    for executor in executors:
        for workers in (1, 2):
            seconds = timed_eval(workers, executor)
            rate = 60.0 * episodes / seconds
            report["speed"][f"{executor}-{workers}"] = {"seconds": seconds, "per_minute": rate}
            print(
                f"{executor:>5}, {workers} worker(s): {episodes} episodes in {seconds:6.1f} s "
                f"= {rate:5.1f} episodes/min",
                flush=True,
            )
        one, two = (report["speed"][f"{executor}-{w}"]["per_minute"] for w in (1, 2))
        print(f"{executor:>5}: speed-up with 2 workers {two / one:.2f}×", flush=True)
    start = time.perf_counter()
    child = subprocess.run(
        [sys.executable, "-c", MEMORY_CHILD, str(args.memory_episodes)],
        check=True,
        capture_output=True,
        text=True,
    )
    samples = json.loads(child.stdout.strip().splitlines()[-1])
    warm, last = samples[min(9, len(samples) - 1)], samples[-1]
    report["memory"] = {
        "episodes": len(samples),
        "rss_mb": samples,
        "seconds": time.perf_counter() - start,
    }
    print(
        f"memory: {len(samples)} episodes in one worker: RSS {warm:.0f} MB after the 10th, "
        f"{last:.0f} MB after the last (growth {last - warm:+.1f} MB; peak {max(samples):.0f} MB)"
    )
    write_json(Path(args.out), report)


if __name__ == "__main__":
    main()
