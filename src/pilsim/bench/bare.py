"""The yardstick of ``pil bench``: a bare JSBSim loop of a scenario's aircraft, rate and frames.

Run as a whole process next to ``pil run`` of the same scenario (``pil bench`` does; so can
``farm-bench``, pair by pair)::

    farm-bench --vs 'python -m pilsim.bench.bare experiments/wake-encounter.toml --duration 600' \\
        -- pil run experiments/wake-encounter.toml --duration 600 --out /tmp/bench-run

It does what a plain JSBSim script of the same flight needs: load the aircraft JSBSim ships,
set the scenario's initial conditions, start the engines, trim, then step ``rate × duration``
times and read, after every step, the properties the pipeline reads
(:data:`pilsim.flight.properties.RAW_PROPERTIES`) through their property nodes, the fastest
way the jsbsim module offers. It imports jsbsim, numpy and that one dependency-free module
(``pilsim``, ``pilsim.bench`` and ``pilsim.flight`` import nothing when loaded).
"""

from __future__ import annotations

import argparse
import sys
import time
import tomllib
from pathlib import Path

__all__ = ["bare_loop", "main"]


def bare_loop(aircraft: str, initial: dict, rate_hz: float, frames: int) -> tuple[float, float]:
    """Set up and step JSBSim ``frames`` times; return (set-up s, loop s). Raises ValueError
    if JSBSim cannot load ``aircraft``."""
    import jsbsim
    import numpy as np

    from pilsim.flight.properties import RAW_PROPERTIES

    start = time.perf_counter()
    fdm = jsbsim.FGFDMExec(None)
    fdm.set_debug_level(0)
    if not fdm.load_model(aircraft):
        raise ValueError(f"JSBSim could not load aircraft {aircraft!r}")
    fdm.set_dt(1.0 / rate_hz)
    fdm["ic/h-sl-ft"] = float(initial.get("altitude_ft", 10000.0))
    fdm["ic/psi-true-deg"] = float(initial.get("heading_deg", 0.0))
    fdm["ic/vc-kts"] = float(initial.get("calibrated_airspeed_kt", 250.0))
    fdm.run_ic()
    fdm.get_propulsion().init_running(-1)
    fdm.run_ic()
    fdm["simulation/do_simple_trim"] = 1
    manager = fdm.get_property_manager()
    getters = [manager.get_node(name, False).get_double_value for name in RAW_PROPERTIES]
    raw = np.empty(len(getters))
    loop_start = time.perf_counter()
    for _ in range(frames):
        fdm.run()
        raw[:] = [get() for get in getters]
    return loop_start - start, time.perf_counter() - loop_start


def main(argv: list[str] | None = None) -> int:
    """``python -m pilsim.bench.bare SCENARIO [--duration S]``: 0, or 2 for bad input."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", type=Path)
    parser.add_argument("--duration", type=float, help="simulated seconds (default: the scenario's)")
    args = parser.parse_args(argv)
    try:
        data = tomllib.loads(args.scenario.read_text(encoding="utf-8"))
    except (OSError, tomllib.TOMLDecodeError) as exc:
        print(f"{args.scenario}: {exc}", file=sys.stderr)
        return 2
    initial, sim = data.get("initial", {}), data.get("simulation", {})
    rate_hz = float(sim.get("rate_hz", 120.0))
    duration_s = args.duration if args.duration is not None else float(sim.get("duration_s", 60.0))
    aircraft = data.get("aircraft", {}).get("name", "737")
    frames = int(round(duration_s * rate_hz))
    try:
        setup_s, loop_s = bare_loop(aircraft, initial, rate_hz, frames)
    except ValueError as exc:
        print(f"{args.scenario}: aircraft.name: {exc}", file=sys.stderr)
        return 2
    print(f"bare JSBSim: {frames} frames of {aircraft} at {rate_hz:g} Hz, loop {loop_s:.3f} s "
          f"({loop_s / max(frames, 1) * 1e6:.2f} us/frame), set-up {setup_s:.3f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
