"""Real-time pacing of the fixed-step loop: wait for each frame's slot, measure lateness.

A frame loop that shares its cores with other programs starts late whenever the scheduler runs
one of them instead; a real-time simulator's host runs its frame loop at real-time priority.
The pacer raises the thread that paces (the loop's) to ``SCHED_FIFO`` when the first frame is
due, so the threads and processes started before it (the block sink, the log writer) keep normal
scheduling, and puts it back when the run ends. Without the right to do so (neither root nor
``CAP_SYS_NICE``) the run goes on at normal priority; the summary says which it was.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable

import numpy as np

# Sleeping is coarse (scheduler granularity ~0.1-1 ms); the last stretch is spun for a precise start.
_SPIN_S = 0.0008
# A real-time thread wakes when its timer fires (no normal thread stands in its way), so it spins
# for much less: spinning at SCHED_FIFO holds a whole core from the block sink and the log.
_SPIN_FIFO_S = 0.0001

REALTIME_PRIORITY = 10
"""SCHED_FIFO priority of a paced frame loop (1-99; low: above every normal thread, below the
kernel's own real-time threads)."""


def _raise_priority(priority: int) -> tuple[str, object]:
    """Put the calling thread under SCHED_FIFO ``priority``: (description, what to restore)."""
    if priority <= 0 or not hasattr(os, "sched_setscheduler"):
        return "normal", None
    try:
        previous = (os.sched_getscheduler(0), os.sched_getparam(0))
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
    except PermissionError:
        return "normal (no permission for SCHED_FIFO: run as root or grant CAP_SYS_NICE)", None
    except OSError as exc:
        return f"normal (SCHED_FIFO refused: {exc.strerror or exc})", None
    return f"SCHED_FIFO priority {priority}", previous


class RealtimePacer:
    """Starts frame ``k`` at ``t0 + k * dt`` on the wall clock.

    Parameters
    ----------
    dt_s : float
        Frame period.
    clock : callable
        Monotonic clock in seconds.
    sleep : callable
        Sleep function.
    """

    def __init__(self, dt_s: float, *, clock: Callable[[], float] = time.perf_counter,
                 sleep: Callable[[float], None] = time.sleep, priority: int = 0) -> None:
        self.dt_s = dt_s
        self._clock = clock
        self._sleep = sleep
        self._t0: float | None = None
        self._lateness: list[float] = []
        self._priority = priority
        self.scheduling = "normal"
        self._restore: object = None
        self._spin_s = _SPIN_S

    def wait(self, index: int) -> None:
        """Block until frame ``index`` is due; record how late it starts."""
        if self._t0 is None:
            self.scheduling, self._restore = _raise_priority(self._priority)
            if self._restore is not None:
                self._spin_s = _SPIN_FIFO_S
        now = self._clock()
        if self._t0 is None:
            self._t0 = now
        due = self._t0 + index * self.dt_s
        remaining = due - now
        if remaining > self._spin_s:
            self._sleep(remaining - self._spin_s)
        while self._clock() < due:
            pass
        self._lateness.append(max(0.0, self._clock() - due))

    def close(self) -> None:
        """Give the thread its scheduling back (call it from the thread that paced)."""
        if self._restore is not None:
            policy, param = self._restore
            self._restore = None
            try:
                os.sched_setscheduler(0, policy, param)
            except OSError:
                pass  # dropping a real-time priority is always allowed; nothing else to do

    def summary(self) -> dict[str, float | int | str]:
        """Lateness percentiles (ms), overruns (frames that started a whole period late), scheduling."""
        if not self._lateness:
            return {"frames": 0, "overruns": 0, "lateness_p50_ms": 0.0, "lateness_p99_ms": 0.0, "lateness_max_ms": 0.0,
                    "scheduling": self.scheduling}
        late = np.asarray(self._lateness)
        return {
            "scheduling": self.scheduling,
            "frames": int(late.size),
            "overruns": int(np.count_nonzero(late > self.dt_s)),
            "lateness_p50_ms": float(np.percentile(late, 50) * 1e3),
            "lateness_p99_ms": float(np.percentile(late, 99) * 1e3),
            "lateness_max_ms": float(late.max() * 1e3),
        }
