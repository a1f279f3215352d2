"""Real-time pacing of the fixed-step loop: wait for each frame's slot, measure lateness."""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

# Sleeping is coarse (scheduler granularity ~0.1-1 ms); the last stretch is spun for a precise start.
_SPIN_S = 0.0008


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

    def __init__(self, dt_s: float, *, clock: Callable[[], float] = time.perf_counter, sleep: Callable[[float], None] = time.sleep) -> None:
        self.dt_s = dt_s
        self._clock = clock
        self._sleep = sleep
        self._t0: float | None = None
        self._lateness: list[float] = []

    def wait(self, index: int) -> None:
        """Block until frame ``index`` is due; record how late it starts."""
        now = self._clock()
        if self._t0 is None:
            self._t0 = now
        due = self._t0 + index * self.dt_s
        remaining = due - now
        if remaining > _SPIN_S:
            self._sleep(remaining - _SPIN_S)
        while self._clock() < due:
            pass
        self._lateness.append(max(0.0, self._clock() - due))

    def summary(self) -> dict[str, float | int]:
        """Lateness percentiles (ms) and overruns (frames that started a whole period late)."""
        if not self._lateness:
            return {"frames": 0, "overruns": 0, "lateness_p50_ms": 0.0, "lateness_p99_ms": 0.0, "lateness_max_ms": 0.0}
        late = np.asarray(self._lateness)
        return {
            "frames": int(late.size),
            "overruns": int(np.count_nonzero(late > self.dt_s)),
            "lateness_p50_ms": float(np.percentile(late, 50) * 1e3),
            "lateness_p99_ms": float(np.percentile(late, 99) * 1e3),
            "lateness_max_ms": float(late.max() * 1e3),
        }
