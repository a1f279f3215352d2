"""Per-frame cost of the motion cueing algorithm, against baselines measured in the same run.

Run by hand: ``python benchmarks/bench_cueing.py [--frames N] [--repeat R]``. Prints the median
cost per frame in µs of

* ``MotionCueing.step`` (from ``AircraftMotion``, paper Eq. 1 included),
* ``MotionCueing.step_cockpit`` (from the cockpit specific force),
* ``MotionCueing.run`` per frame (offline arrays, same kernel),

with default settings and with the adaptive gain on in all three linear channels, each as a ratio
to two baselines:

* ``lfilter1``: one ``scipy.signal.lfilter`` call on a length-1 array with state (``zi``) for one
  third-order filter, i.e. what filtering *one* channel per frame costs the naive way; the
  algorithm has six high-pass channels, two tilt low-passes and three sensitivity filters;
* ``loop6mul``: one iteration of a bare Python loop doing 6 float multiplies, the floor of any
  per-frame Python code.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import time

import numpy as np
from scipy.signal import lfilter, lfilter_zi

from pilsim.cueing import MotionCueing
from pilsim.scenario.cueing import CueingConfig
from pilsim.signals import AircraftMotion
from pilsim.units import G0_MPS2

DT_S = 1.0 / 120.0


def _inputs(n: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(0)
    t = np.arange(n) * DT_S
    f = np.column_stack([np.sin(0.7 * t), 0.5 * np.sin(1.3 * t), -G0_MPS2 + np.sin(2.9 * t)])
    w = np.column_stack([0.2 * np.sin(0.9 * t), 0.1 * np.sin(0.4 * t), 0.05 * np.sin(1.7 * t)])
    return f + rng.normal(0, 0.1, f.shape), w


def _motions(f: np.ndarray, w: np.ndarray) -> list[AircraftMotion]:
    fixed = {"r_pilot_body_m": np.array([12.0, 0.0, -1.0])}
    out = []
    for k in range(f.shape[0]):
        values = {
            "f_cg_body_mps2": f[k],
            "omega_body_radps": w[k],
            "omega_dot_body_radps2": np.zeros(3),
            **fixed,
        }
        rest = {
            fld.name: (np.zeros(3) if "ndarray" in str(fld.type) else 0.0)
            for fld in dataclasses.fields(AircraftMotion)
            if fld.name not in values
        }
        out.append(AircraftMotion(**values, **rest))
    return out


def _per_frame_us(fn, n: int) -> float:
    start = time.perf_counter()
    fn()
    return (time.perf_counter() - start) / n * 1e6


def _lfilter1(n: int) -> float:
    b, a = [1.0, 0.0, 0.0, 0.0], [1.0, 6.0, 10.0, 2.0]
    zi = lfilter_zi(b, a) * 0.0
    x = np.ones(1)

    def go():
        z = zi
        for _ in range(n):
            _, z = lfilter(b, a, x, zi=z)

    return _per_frame_us(go, n)


def _loop6mul(n: int) -> float:
    def go():
        a = b = c = d = e = f = 1.0000001
        for _ in range(n):
            a *= 1.0000001
            b *= 1.0000001
            c *= 1.0000001
            d *= 1.0000001
            e *= 1.0000001
            f *= 1.0000001

    return _per_frame_us(go, n)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=20000)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    n = args.frames
    f, w = _inputs(n)
    motions = _motions(f, w)
    f_rows, w_rows = list(f), list(w)
    configs = {
        "default": CueingConfig(),
        "adaptive": CueingConfig.model_validate(
            {ch: {"adaptive": {"enabled": True}} for ch in ("surge", "sway", "heave")}
        ),
    }
    results: dict[str, list[float]] = {"lfilter1": [], "loop6mul": []}
    for _ in range(args.repeat):
        results["lfilter1"].append(_lfilter1(n))
        results["loop6mul"].append(_loop6mul(n))
        for name, config in configs.items():
            mca = MotionCueing(config, dt_s=DT_S)

            def stepping():
                for m in motions:  # outputs dropped, as in the closed loop
                    mca.step(m)

            def stepping_cockpit():
                for a, b in zip(f_rows, w_rows):
                    mca.step_cockpit(a, b)

            results.setdefault(f"step[{name}]", []).append(_per_frame_us(stepping, n))
            mca.reset()
            results.setdefault(f"step_cockpit[{name}]", []).append(_per_frame_us(stepping_cockpit, n))
            mca.reset()
            results.setdefault(f"run[{name}]", []).append(_per_frame_us(lambda: mca.run(f, w), n))
    med = {k: statistics.median(v) for k, v in results.items()}
    print(f"frames per measurement: {n}, repeats: {args.repeat}, dt = 1/120 s (median of repeats)")
    print(f"{'case':<24}{'µs/frame':>10}{'/ lfilter1':>12}{'/ loop6mul':>12}")
    for key, us in med.items():
        print(f"{key:<24}{us:>10.2f}{us / med['lfilter1']:>12.2f}{us / med['loop6mul']:>12.1f}")


if __name__ == "__main__":
    main()
