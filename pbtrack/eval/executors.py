"""Where episodes run: a local process pool (the default) or Ray.

Both hand each finished episode's record to ``on_record`` in the parent process, as soon as
it finishes, in whatever order episodes finish. Records do not depend on the executor: an
episode is its scenario, overrides and seed, and runs the same anywhere.
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import logging
import multiprocessing
import os
import signal
import socket
import threading
import time
from collections import Counter, deque
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from pbtrack import plugins
from pbtrack.errors import MissingExtraError, ScenarioError
from pbtrack.eval import ray_auth
from pbtrack.eval.episode import run_episode, run_registered
from pbtrack.world.bullet import silenced
from pbtrack.world.world import remove_folders

log = logging.getLogger(__name__)

OnRecord = Callable[[dict[str, Any]], None]
DIED = "the worker process died while running this episode, alone, twice"
PARENT_POLL = 0.5
"""How often a worker looks whether its parent still lives [s]."""
STOP_GRACE = 5.0
"""How long the workers of a finished or stopped pool have to end on SIGTERM [s]."""


def failed_record(spec: dict[str, Any], error: str) -> dict[str, Any]:
    return {**spec, "status": "failed", "error": error, "timing": {}}


def registered_plugins() -> list[tuple[str, str, str]]:
    """This process's ``pbtrack.register`` registrations, to hand to the workers; each is
    imported again here first, so that one a worker could not import is refused at once.

    Raises:
        ScenarioError: a factory that cannot be imported by its name.
    """
    registered = plugins.registrations()
    try:
        plugins.restore(registered)
    except ValueError as exc:
        raise ScenarioError("pbtrack.register", None, str(exc)) from None
    return registered


def _worker_init(parent: int, registered: Sequence[tuple[str, str, str]] = ()) -> None:
    """Register the parent's plug-ins, ignore Ctrl-C (the parent's to handle) and end when
    the parent dies.

    A parent killed with SIGKILL cannot stop its workers; each worker watches instead, with
    the kernel's parent-death signal where there is one (Linux) and a thread that polls its
    parent's id everywhere.
    """
    plugins.restore(registered)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _terminated)  # the pool's end: leave no model folder
    with contextlib.suppress(Exception):
        libc = ctypes.CDLL(ctypes.util.find_library("c") or None, use_errno=True)
        libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    if os.getppid() != parent:  # the parent died before the signal was asked for
        os._exit(1)

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(PARENT_POLL)
        remove_folders()
        os._exit(1)

    threading.Thread(target=watch, name="pbtrack-parent-watch", daemon=True).start()


def _terminated(signum: int, frame: object) -> None:
    """A worker told to end (the pool is done, or stopped): its worlds' folders removed,
    then gone at once, as the signal's default would."""
    remove_folders()
    os._exit(128 + signum)


def run_local(
    specs: Sequence[dict[str, Any]],
    workers: int,
    on_record: OnRecord,
    task: Callable[[dict[str, Any]], dict[str, Any]] = run_episode,
) -> None:
    """Run ``specs`` on ``workers`` processes (each keeps one PyBullet world); ``task``
    turns a spec into its record (an importable function: the workers are spawned).

    A worker that dies (killed, out of memory) breaks the pool, and which of the episodes
    in flight killed it cannot be told: a new pool takes over, and those episodes run again
    one at a time, each alone in a pool of one, so that a death is the episode's own. One
    that dies alone twice is recorded as failed; the others are not charged. Ctrl-C stops
    the workers at once; finished episodes are already recorded.
    """
    context = multiprocessing.get_context("spawn")  # no forked PyBullet or thread state
    registered = registered_plugins()
    todo = deque(specs)
    suspects: deque[dict[str, Any]] = deque()
    deaths: Counter[str] = Counter()
    while todo or suspects:
        alone = bool(suspects)
        queue = suspects if alone else todo
        size = 1 if alone else workers
        pool = ProcessPoolExecutor(
            size,
            mp_context=context,
            initializer=_worker_init,
            initargs=(os.getpid(), registered),
        )
        running: dict[Future[dict[str, Any]], dict[str, Any]] = {}
        try:
            while queue or running:
                while queue and len(running) < 2 * size and not (alone and running):
                    spec = queue.popleft()
                    running[pool.submit(task, spec)] = spec
                finished, _ = wait(running, return_when=FIRST_COMPLETED)
                for future in finished:
                    record = future.result()  # raises BrokenProcessPool if a worker died
                    del running[future]
                    on_record(record)
        except BrokenProcessPool:
            log.warning("a worker process died; %d episode(s) in flight go again", len(running))
            for future, spec in running.items():
                if future.done() and future.exception() is None:
                    on_record(future.result())
                    continue
                if alone:
                    deaths[spec["id"]] += 1
                if deaths[spec["id"]] >= 2:
                    on_record(failed_record(spec, DIED))
                else:
                    suspects.append(spec)
        finally:
            _stop(pool)


def _stop(pool: ProcessPoolExecutor) -> None:
    """Shut the pool down without waiting for episodes in flight (after Ctrl-C, or done).

    A worker still alive ``STOP_GRACE`` seconds after SIGTERM is killed: one whose handler
    cannot run (stuck in C code, or already in its interpreter's exit) would otherwise keep
    the executor's manager thread, which joins every worker without a timeout, and with it
    this process's own exit, waiting for ever.
    """
    processes = list(getattr(pool, "_processes", {}).values())  # the executor's own workers
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        if process.is_alive():
            process.terminate()
    deadline = time.monotonic() + STOP_GRACE
    for process in processes:
        process.join(timeout=max(0.0, deadline - time.monotonic()))
    for process in processes:
        if process.is_alive():
            log.warning("worker %s did not end on SIGTERM; killed", process.pid)
            process.kill()
            process.join()


RAY_CONNECT_TIMEOUT = 5.0
"""How long to wait for a Ray cluster's address to answer [s]."""


def check_reachable(address: str, timeout: float = RAY_CONNECT_TIMEOUT) -> None:
    """Fail in ``timeout`` seconds, with one line, when nothing listens at a Ray address
    (``HOST:PORT`` or ``ray://HOST:PORT``; ``auto`` and ``local`` are Ray's to resolve):
    Ray itself would retry for minutes, with only its own log lines to show."""
    if address in ("auto", "local"):
        return
    target = address.split("://", 1)[-1]
    host, sep, port_text = target.rpartition(":")
    if not sep or not port_text.isdigit() or not host:
        raise ScenarioError("--address", None, f"expected HOST:PORT (got {address!r})")
    if not 1 <= int(port_text) <= 65535:
        raise ScenarioError("--address", None, f"the port must be 1–65535 (got {port_text})")
    try:
        with socket.create_connection((host.strip("[]"), int(port_text)), timeout=timeout):
            pass
    except (OSError, ValueError) as exc:
        reason = (
            "no answer"
            if isinstance(exc, TimeoutError)
            else (getattr(exc, "strerror", None) or str(exc))
        )
        raise ScenarioError(
            "--address",
            None,
            f"no Ray cluster answers at {address} ({reason} within {timeout:g} s); "
            "start one with `ray start --head`, or leave --address out for a local Ray",
        ) from None


@contextlib.contextmanager
def ray_session(workers: int, address: str | None) -> Iterator[None]:
    """Ray, connected for the duration: to the cluster at ``address`` (which must have
    pbtrack installed on its nodes, and whose token this machine must hold: see
    :mod:`pbtrack.eval.ray_auth`), or a local Ray with ``workers`` CPUs. Entered before a
    suite's folder is touched, so that a Ray that cannot be had leaves nothing behind."""
    local = contextlib.nullcontext() if address else ray_auth.local_ray_environment()
    with local:
        try:
            import ray
        except ImportError:
            raise MissingExtraError(
                "--executor ray needs Ray, an optional extra: pip install 'pbtrack[ray]'"
            ) from None
        source = None
        if address:
            check_reachable(address)
            source = ray_auth.check_token(address)
        _ray_init(ray, workers, address, source)
        try:
            yield
        finally:
            ray.shutdown()


def _ray_init(ray: Any, workers: int, address: str | None, token_source: str | None) -> None:
    """``ray.init``, its failures in one line."""
    # A running cluster takes its resources as they are, and is sent the users' plug-ins;
    # a local Ray gets ``workers`` CPUs, and its workers import plug-ins as this process does.
    sources = plugins.user_sources()
    options = (
        ({"runtime_env": {"py_modules": sources}} if sources else {})
        if address
        else {"num_cpus": workers, "include_dashboard": False}
    )
    ours = signal.getsignal(signal.SIGTERM)  # Ray puts its own in; a SIGTERM stays ours
    refused = getattr(ray.exceptions, "AuthenticationError", ())  # Ray 2.52 and newer
    try:
        with silenced():  # Ray's C++ client logs each retry; a failure is said in one line
            ray.init(
                address=address or "local",  # a Ray of its own, even beside a running one
                log_to_driver=False,
                logging_level=logging.WARNING,
                ignore_reinit_error=True,
                **options,
            )
    except refused:
        if not address:
            raise
        raise ray_auth.refused(address, token_source) from None
    except ConnectionError as exc:
        if not address:
            raise
        raise ScenarioError(
            "--address", None, f"no Ray cluster could be joined at {address} ({exc})"
        ) from None
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, ours)


def run_ray(specs: Sequence[dict[str, Any]], workers: int, on_record: OnRecord) -> None:
    """Run ``specs`` as Ray tasks, inside a :func:`ray_session`."""
    import ray

    registered = registered_plugins()
    task = ray.remote(num_cpus=1, max_retries=1)(run_registered)
    todo = deque(specs)
    running: dict[Any, dict[str, Any]] = {}
    capacity = 2 * max(1, int(ray.cluster_resources().get("CPU", workers)))
    try:
        while todo or running:
            while todo and len(running) < capacity:
                spec = todo.popleft()
                running[task.remote(spec, registered)] = spec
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
