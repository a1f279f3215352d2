"""Real-time factor of the default experiment against a bare JSBSim loop, measured in one run.

Run by hand: ``python benchmarks/bench_loop.py [SCENARIO] [--repeat N]``. Prints frames per second
of (a) the bare JSBSim loop on the scenario's aircraft (``fdm.run()`` only), (b) the pilsim loop
without logging, and (c) the full ``pil run`` pipeline with MCAP logging, with their ratios.
"""

from __future__ import annotations

import argparse
import io
import statistics
import time
from pathlib import Path

from pilsim.runner import execute, prepare_run
from pilsim.runner.loop import run_loop
from pilsim.scenario import load_scenario

DEFAULT = Path(__file__).resolve().parents[1] / "experiments" / "wake-encounter.toml"


class _NullRecorder:
    def write(self, *args):
        pass

    def finish(self):
        pass


def _bare_jsbsim(prepared, n_frames: int) -> float:
    fdm = next(s for s in prepared.stages if s.name == 'flight').flight._fdm  # the same trimmed instance, stepped alone
    start = time.perf_counter()
    for _ in range(n_frames):
        fdm.run()
    return n_frames / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", type=Path, default=DEFAULT)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    scenario = load_scenario(args.scenario)
    sim = scenario.simulation
    n_frames = int(round(sim.duration_s * sim.rate_hz))
    rows: dict[str, list[float]] = {"bare_jsbsim": [], "loop_no_log": [], "full_pipeline": []}
    for _ in range(args.repeat):
        prepared = prepare_run(scenario, args.scenario)
        rows["bare_jsbsim"].append(_bare_jsbsim(prepared, n_frames))
        prepared.close()
        prepared = prepare_run(scenario, args.scenario)
        result = run_loop(prepared.stages, rate_hz=sim.rate_hz, n_frames=n_frames, recorder=_NullRecorder())
        rows["loop_no_log"].append(result.frames / result.wall_time_s)
        prepared.close()
        prepared = prepare_run(scenario, args.scenario)
        result = execute(prepared, io.BytesIO())
        rows["full_pipeline"].append(result.frames / result.wall_time_s)
        prepared.close()
    base = statistics.median(rows["bare_jsbsim"])
    print(f"scenario {scenario.name}: {n_frames} frames at {sim.rate_hz:g} Hz, median of {args.repeat}")
    for name, values in rows.items():
        fps = statistics.median(values)
        print(f"  {name:14s} {fps:10.0f} frames/s  {fps / sim.rate_hz:7.1f}x real time  {fps / base:5.2f} x bare JSBSim")


if __name__ == "__main__":
    main()
