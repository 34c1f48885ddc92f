"""Where episodes run: a local process pool (the default) or Ray.

Both hand each finished episode's record to ``on_record`` in the parent process, as soon as
it finishes, in whatever order episodes finish. Records do not depend on the executor: an
episode is its scenario, overrides and seed, and runs the same anywhere.
"""

from __future__ import annotations

import logging
import multiprocessing
import signal
from collections import Counter, deque
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from pbtrack.errors import MissingExtraError
from pbtrack.eval.episode import run_episode

log = logging.getLogger(__name__)

OnRecord = Callable[[dict[str, Any]], None]
DIED = "the worker process died while running this episode (twice)"


def failed_record(spec: dict[str, Any], error: str) -> dict[str, Any]:
    return {**spec, "status": "failed", "error": error, "timing": {}}


def _worker_init() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle


def run_local(specs: Sequence[dict[str, Any]], workers: int, on_record: OnRecord) -> None:
    """Run ``specs`` on ``workers`` processes (each keeps one PyBullet world).

    A worker that dies (killed, out of memory) breaks the pool: a new pool takes over, and
    the episodes that were in flight run again; one in flight at two such deaths is
    recorded as failed. Ctrl-C stops the workers at once; finished episodes are already
    recorded.
    """
    context = multiprocessing.get_context("spawn")  # no forked PyBullet or thread state
    todo = deque(specs)
    deaths: Counter[str] = Counter()
    while todo:
        pool = ProcessPoolExecutor(workers, mp_context=context, initializer=_worker_init)
        running: dict[Future[dict[str, Any]], dict[str, Any]] = {}
        try:
            while todo or running:
                while todo and len(running) < 2 * workers:
                    spec = todo.popleft()
                    running[pool.submit(run_episode, spec)] = spec
                finished, _ = wait(running, return_when=FIRST_COMPLETED)
                for future in finished:
                    record = future.result()  # raises BrokenProcessPool if a worker died
                    del running[future]
                    on_record(record)
        except BrokenProcessPool:
            log.warning("a worker process died; %d episodes in flight go again", len(running))
            for future, spec in running.items():
                if future.done() and future.exception() is None:
                    on_record(future.result())
                    continue
                deaths[spec["id"]] += 1
                if deaths[spec["id"]] >= 2:
                    on_record(failed_record(spec, DIED))
                else:
                    todo.appendleft(spec)
        finally:
            _stop(pool)


def _stop(pool: ProcessPoolExecutor) -> None:
    """Shut the pool down without waiting for episodes in flight (after Ctrl-C, or done)."""
    processes = list(getattr(pool, "_processes", {}).values())  # the executor's own workers
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        if process.is_alive():
            process.terminate()
    for process in processes:
        process.join(timeout=5.0)


def run_ray(
    specs: Sequence[dict[str, Any]], workers: int, address: str | None, on_record: OnRecord
) -> None:
    """Run ``specs`` as Ray tasks: on the cluster at ``address`` (which must have pbtrack
    installed on its nodes), or on a local Ray with ``workers`` CPUs."""
    try:
        import ray
    except ImportError:
        raise MissingExtraError(
            "--executor ray needs Ray, an optional extra: pip install 'pbtrack[ray]'"
        ) from None
    # a running cluster takes its resources as they are; a local Ray gets ``workers`` CPUs
    local = {} if address else {"num_cpus": workers, "include_dashboard": False}
    ray.init(
        address=address,
        log_to_driver=False,
        logging_level=logging.WARNING,
        ignore_reinit_error=True,
        **local,
    )
    try:
        task = ray.remote(num_cpus=1, max_retries=1)(run_episode)
        todo = deque(specs)
        running: dict[Any, dict[str, Any]] = {}
        capacity = 2 * max(1, int(ray.cluster_resources().get("CPU", workers)))
        while todo or running:
            while todo and len(running) < capacity:
                spec = todo.popleft()
                running[task.remote(spec)] = spec
            finished, _ = ray.wait(list(running), num_returns=1)
            for ref in finished:
                spec = running.pop(ref)
                try:
                    record = ray.get(ref)
                except ray.exceptions.RayError as exc:  # the task's worker died twice
                    record = failed_record(spec, f"{type(exc).__name__}: {exc}"[:2000])
                on_record(record)
    finally:
        for ref in running:
            ray.cancel(ref, force=True)
        ray.shutdown()
