"""Per-frame cost of the vestibular block, as a ratio against a baseline measured in the same run.

Baseline: one tiny numpy call, ``np.add(a, b, out=c)`` on three preallocated (3,) float arrays,
the unit that per-frame budgets on small arrays are counted in. Absolute microseconds vary between
machines; the ratio says how many such calls one ``step`` costs.

Run: ``python benchmarks/bench_perception.py``.
"""

from __future__ import annotations

import time

import numpy as np

from pilsim.perception import CuePerception, VestibularModel, cue_fidelity_metrics
from pilsim.scenario.perception import PerceptionConfig, VestibularModelSet

DT_S = 1.0 / 120.0
CALLS = 50_000
REPEATS = 7


def _best_us_per_call(func, calls: int = CALLS) -> float:
    """Best of REPEATS timings of ``calls`` calls, in microseconds per call."""
    best = float("inf")
    for _ in range(REPEATS):
        start = time.perf_counter()
        for _ in range(calls):
            func()
        best = min(best, time.perf_counter() - start)
    return best / calls * 1e6


def main() -> None:
    a, b, c = np.ones(3), np.ones(3), np.empty(3)
    baseline_us = _best_us_per_call(lambda: np.add(a, b, out=c))

    f = np.array([0.3, -0.1, -9.7])
    w = np.array([0.01, 0.02, -0.01])
    rows: list[tuple[str, float]] = []
    for model_set in VestibularModelSet:
        vm = VestibularModel(PerceptionConfig(model=model_set), DT_S)
        vm.reset(f, w)
        rows.append((f"VestibularModel.step ({model_set.value})",
                     _best_us_per_call(lambda vm=vm: vm.step(f, w))))

    vm = VestibularModel(PerceptionConfig(), DT_S)
    m, z = vm.kernel.transition, np.zeros(vm.kernel.transition.shape[0])
    rows.append((f"kernel product alone ({m.shape[0]}x{m.shape[1]} @ vector)",
                 _best_us_per_call(lambda: m @ z)))

    pair = CuePerception(PerceptionConfig(), DT_S)
    rows.append(("CuePerception.step (aircraft + simulator)", _best_us_per_call(
        lambda: pair.step(f_aircraft_mps2=f, omega_aircraft_radps=w,
                          f_simulator_mps2=f, omega_simulator_radps=w))))

    n = 12_000
    big_f = np.tile(f, (n, 1))
    big_w = np.tile(w, (n, 1))
    rows.append(("VestibularModel.run, per sample (N = 12000)",
                 _best_us_per_call(lambda: vm.run(big_f, big_w), calls=3) / n))

    print(f"baseline: np.add on (3,) arrays with out=  {baseline_us:8.3f} us  (ratio 1.0)")
    for name, us in rows:
        print(f"{name:<52s} {us:8.3f} us  ratio {us / baseline_us:6.1f}")

    # Offline metrics on ten minutes at 120 Hz: a cost per run, not per frame.
    rng = np.random.default_rng(0)
    n = int(600.0 / DT_S)
    t = np.arange(n) * DT_S
    air = (rng.normal(0.0, 0.2, (n, 3)), rng.normal(0.0, 0.05, (n, 3)))
    sim = (0.5 * air[0], 0.5 * air[1])
    start = time.perf_counter()
    cue_fidelity_metrics(t, aircraft=air, simulator=sim)
    print(f"cue_fidelity_metrics, 600 s at 120 Hz (72000 samples): "
          f"{(time.perf_counter() - start) * 1e3:.0f} ms per call")


if __name__ == "__main__":
    main()
