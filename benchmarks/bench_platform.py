"""Per-frame cost of ``HexapodPlatform.step`` (a script, not a test).

Prints µs per call and the ratio to two baselines measured in the same run:

* ``numpy 6x3``: one bare numpy operation on a (6, 3) array (``a @ R.T + b``), the floor of any
  per-leg computation;
* ``IK call``: one :func:`pilsim.platform.inverse_kinematics` of a single pose (lengths,
  Jacobian) — the generic, batched kinematics.

Cases: small motion (10 % of the limits, no intervention), busy motion (all DOFs at 50 %), and
abusive commands (huge steps: the governor's fallback path).

Run: ``python benchmarks/bench_platform.py``
"""

from __future__ import annotations

import math
import time

import numpy as np

from pilsim.platform import N_INTERVENTIONS, HexapodPlatform, Intervention, inverse_kinematics
from pilsim.scenario.platform import PlatformConfig
from pilsim.signals import PlatformCommand

DT = 1.0 / 120.0


def _per_call_us(fn, n: int) -> float:
    fn()
    best = math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        best = min(best, (time.perf_counter() - t0) / n)
    return best * 1e6


def _step_cost(plat: HexapodPlatform, commands: np.ndarray) -> tuple[float, dict[str, int]]:
    cmds = [PlatformCommand(c, np.zeros(6), np.zeros(6)) for c in commands]
    plat.reset()
    t0 = time.perf_counter()
    totals = np.zeros(N_INTERVENTIONS, dtype=np.int64)
    for c in cmds:
        totals += plat.step(c).interventions
    cost = (time.perf_counter() - t0) / len(cmds) * 1e6
    return cost, {k.name.lower(): int(totals[k]) for k in Intervention if totals[k]}


def main() -> None:
    cfg = PlatformConfig()
    plat = HexapodPlatform(cfg, dt_s=DT, seed=0)
    geo = plat.params.geometry
    lim = plat.params.limits
    a = np.random.default_rng(0).normal(size=(6, 3))
    rot = np.eye(3)
    b = np.ones((6, 3))
    pose = np.array([0.1, -0.05, 0.02, 0.05, 0.03, -0.02])
    base_np = _per_call_us(lambda: a @ rot.T + b, 20000)
    base_ik = _per_call_us(lambda: inverse_kinematics(pose, geo), 5000)

    n = 2400
    t = np.arange(n) * DT
    f = np.array([0.2, 0.3, 0.5, 0.4, 0.25, 0.15])
    capability = np.minimum(
        lim.excursion,
        np.minimum(lim.velocity / (2 * np.pi * f), lim.acceleration / (2 * np.pi * f) ** 2),
    )
    cases = {
        "small (10 %, one axis)": np.column_stack(
            [0.1 * lim.excursion[0] * np.sin(2 * np.pi * 0.5 * t)] + [np.zeros(n)] * 5
        ),
        "small (10 %, all axes)": 0.1 * capability * np.sin(2 * np.pi * f * t[:, None]),
        "busy (50 %, all axes)": 0.5 * capability * np.sin(2 * np.pi * f * t[:, None]),
        "abusive (random 3x steps)": np.repeat(
            np.random.default_rng(1).normal(size=(n // 30, 6)) * lim.excursion * 3, 30, axis=0
        ),
    }
    print(f"baseline numpy 6x3 op : {base_np:8.2f} us")
    print(f"baseline IK call      : {base_ik:8.2f} us")
    print(f"{'case':28s} {'us/step':>8s} {'x numpy':>8s} {'x IK':>6s}  interventions")
    for name, cmd in cases.items():
        cost, counts = _step_cost(plat, cmd)
        print(f"{name:28s} {cost:8.1f} {cost / base_np:8.0f} {cost / base_ik:6.1f}  {counts}")


if __name__ == "__main__":
    main()
