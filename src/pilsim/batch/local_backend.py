"""Local execution of a batch: a process pool, one JSBSim instance per worker process at a time.

Workers are started with the ``spawn`` method: each is a fresh interpreter, so no JSBSim state,
open file or native-output redirection is ever shared or inherited. At most one run per worker is
submitted at a time (the rest wait here), so a Ctrl-C leaves no queue to drain, and when a worker
dies the runs that were in flight are known exactly.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
from collections import Counter, deque
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from pilsim.batch.run import BackendKind
from pilsim.batch.worker import init_pool_worker, lost_run, run_one_in_pool, warm_up
from pilsim.batch.expand import RunSpec

# A run in flight when its worker dies this many times is recorded as failed, not retried.
_MAX_CRASHES = 2
# Time the interrupted runs get to close their logs and write their records, s.
_STOP_TIMEOUT_S = 30.0

RunFunction = Callable[[RunSpec, str], dict[str, Any]]


def default_workers() -> int:
    """One worker per core this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - platforms without affinity masks
        return os.cpu_count() or 1


class ProcessPoolBackend:
    """Runs a batch in a :class:`~concurrent.futures.ProcessPoolExecutor`.

    Parameters
    ----------
    workers : int
        Worker processes.
    run : callable, optional
        The task, ``run(spec, out_dir) -> metrics``; tests replace it.
    """

    name = BackendKind.PROCESSES

    def __init__(self, workers: int, *, run: RunFunction = run_one_in_pool) -> None:
        if workers < 1:
            raise ValueError(f"workers must be at least 1, got {workers}")
        self.workers = workers
        self._run = run
        self._pool: ProcessPoolExecutor | None = None
        self._running: dict[Future, RunSpec] = {}
        self._out_dir = ""

    def __enter__(self) -> ProcessPoolBackend:
        self._pool = self._new_pool()
        return self

    def __exit__(self, *exc: object) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def _new_pool(self) -> ProcessPoolExecutor:
        context = multiprocessing.get_context("spawn")
        return ProcessPoolExecutor(self.workers, mp_context=context, initializer=init_pool_worker)

    def warm_up(self) -> None:
        """Start every worker and let it import the pipeline (benchmarks time runs, not start-up)."""
        futures = [self._pool.submit(warm_up) for _ in range(self.workers)]
        for future in futures:
            future.result()

    def results(self, specs: Sequence[RunSpec], out_dir: str) -> Iterator[tuple[RunSpec, dict[str, Any]]]:
        """Run ``specs`` and yield ``(spec, metrics)`` as each run ends (in completion order)."""
        self._out_dir = out_dir
        pending = deque(specs)
        # Runs that were in flight when a worker died run one at a time until each has passed,
        # so a crash can only take down the run that causes it.
        suspects: deque[RunSpec] = deque()
        crashes: Counter[str] = Counter()
        while pending or suspects or self._running:
            broken = False
            if suspects:
                if not self._running:
                    broken = not self._submit(suspects, out_dir)
            else:
                while pending and len(self._running) < self.workers and not broken:
                    broken = not self._submit(pending, out_dir)
            if broken:
                # A worker died after the last results came in: the pool refuses new runs.
                yield from self._recover(suspects, crashes)
                continue
            done, _ = wait(self._running, return_when=FIRST_COMPLETED)
            for future in done:
                spec = self._running.pop(future)
                try:
                    yield spec, future.result()
                except BrokenProcessPool:
                    broken = True
                    self._running[future] = spec
                except Exception as exc:  # noqa: BLE001 - e.g. a spec that does not pickle
                    yield spec, lost_run(spec, out_dir, type(exc).__name__, str(exc))
            if broken:
                yield from self._recover(suspects, crashes)

    def _submit(self, queue: deque, out_dir: str) -> bool:
        """Start the first run of ``queue``; False (the run left queued) when the pool is broken."""
        try:
            future = self._pool.submit(self._run, queue[0], out_dir)
        except BrokenProcessPool:
            return False
        self._running[future] = queue.popleft()
        return True

    def _recover(self, suspects: deque, crashes: Counter) -> Iterator[tuple[RunSpec, dict[str, Any]]]:
        # A dead worker breaks the whole pool: every run in flight is lost with it. Each is tried
        # again alone in a new pool; a run whose worker dies while it runs alone, or that was in
        # flight at _MAX_CRASHES crashes, is the cause and is recorded as failed.
        alone = len(self._running) == 1
        # A broken pool fails every run in flight at once; a run that was just finishing still
        # finishes (then its result counts), so wait for each to settle either way.
        wait(self._running, timeout=_STOP_TIMEOUT_S)
        lost = []
        for future, spec in self._running.items():
            if future.done() and future.exception() is None:
                yield spec, future.result()
            else:
                lost.append(spec)
        self._running.clear()
        self._pool.shutdown(wait=True, cancel_futures=True)
        self._pool = self._new_pool()
        for spec in lost:
            crashes[spec.run_id] += 1
            if alone or crashes[spec.run_id] >= _MAX_CRASHES:
                detail = f"the worker process died {crashes[spec.run_id]} times during this run"
                yield spec, lost_run(spec, self._out_dir, "worker_crashed", detail)
            else:
                suspects.append(spec)

    def stop(self) -> list[tuple[RunSpec, dict[str, Any]]]:
        """After a Ctrl-C: interrupt the runs in flight and collect their records.

        The terminal's Ctrl-C reaches the workers too; a ``kill -INT`` of this process alone does
        not, so it is passed on. Each interrupted run closes its log and records itself as
        ``interrupted`` (redone by the next batch).
        """
        for child in multiprocessing.active_children():
            if child.pid is not None:
                try:
                    os.kill(child.pid, signal.SIGINT)
                except ProcessLookupError:
                    pass
        done, _ = wait(self._running, timeout=_STOP_TIMEOUT_S)
        out = []
        for future in done:
            try:
                out.append((self._running[future], future.result()))
            except Exception:  # noqa: BLE001 - a run lost on the way out is redone next time
                pass
        self._running.clear()
        return out
