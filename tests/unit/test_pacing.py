"""The real-time pacer: frame slots on the wall clock, lateness, and the loop thread's priority."""

from __future__ import annotations

import os
import threading

import pytest

from pilsim.runner.pacing import RealtimePacer


class _Clock:
    """A wall clock that moves 0.1 ms on every read (the pacer spins on it) and when slept on."""

    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        self.now += 1e-4
        return self.now

    def sleep(self, seconds: float) -> None:
        self.now += seconds


def test_frames_start_on_their_slots_and_lateness_is_measured():
    clock = _Clock()
    pacer = RealtimePacer(0.01, clock=clock, sleep=clock.sleep)
    pacer.wait(0)
    clock.now += 0.025  # frame 0 ran long: frame 1 is due at +0.01 and starts 15 ms late
    pacer.wait(1)
    pacer.wait(3)  # on time again: the pacer sleeps to its slot at +0.03
    assert clock.now == pytest.approx(100.03, abs=5e-4)
    summary = pacer.summary()
    assert summary["frames"] == 3 and summary["overruns"] == 1
    assert summary["lateness_max_ms"] == pytest.approx(15.5, abs=0.2)  # 15 ms + five clock reads
    assert summary["lateness_p50_ms"] < 0.5
    assert summary["scheduling"] == "normal"


def test_the_pacing_thread_runs_at_realtime_priority_and_gets_its_own_back():
    if not hasattr(os, "sched_setscheduler"):
        pytest.skip("no POSIX scheduling on this platform")
    seen = {}

    def loop() -> None:
        pacer = RealtimePacer(0.001, priority=5)
        before = os.sched_getscheduler(0)
        for k in range(3):
            pacer.wait(k)
        seen["during"] = os.sched_getscheduler(0)
        pacer.close()
        seen["after"], seen["before"] = os.sched_getscheduler(0), before
        seen["summary"] = pacer.summary()["scheduling"]

    # On its own thread: the test process's main thread keeps its scheduling whatever happens.
    thread = threading.Thread(target=loop)
    thread.start()
    thread.join()
    assert seen["after"] == seen["before"] == os.SCHED_OTHER
    if seen["summary"].startswith("normal (no permission"):
        assert seen["during"] == os.SCHED_OTHER  # not root: the run goes on at normal priority
    else:
        assert seen["summary"] == "SCHED_FIFO priority 5"
        assert seen["during"] == os.SCHED_FIFO
