"""The ``pil`` command line. All path handling and exit codes live here.

Exit codes: 0 success; 1 a run that failed or diverged after it started (its log is closed);
2 bad input (one line on stderr naming the file, the key and the problem); 130 Ctrl-C.
"""

from __future__ import annotations

import json
import math
import sys
from datetime import datetime
from pathlib import Path

import click

from pilsim import __version__
from pilsim.scenario import ConfigError, load_scenario

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130


def _bad_input(message: str) -> "click.exceptions.Exit":
    click.echo(f"pil: error: {message}", err=True)
    return click.exceptions.Exit(EXIT_BAD_INPUT)


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, "--version", prog_name="pil")
def main() -> None:
    """pilsim: fly JSBSim through a scenario, cue its motion on a hexapod model, judge the cues."""


@main.command()
@click.argument("scenario_file", type=click.Path(path_type=Path))
def validate(scenario_file: Path) -> None:
    """Check SCENARIO_FILE (TOML) without running it: keys, types, ranges, aircraft."""
    from pilsim.runner import find_aircraft

    try:
        scenario = load_scenario(scenario_file)
        source = find_aircraft(scenario, scenario_file)
    except ConfigError as exc:
        raise _bad_input(str(exc)) from None
    where = "JSBSim" if source.shipped else str(source.xml_path.parent.parent)
    click.echo(
        f"{scenario_file}: ok: {scenario.name}, aircraft {source.name} ({where}), "
        f"{scenario.simulation.duration_s:g} s at {scenario.simulation.rate_hz:g} Hz, seed {scenario.simulation.seed}"
    )


@main.command()
@click.argument("scenario_file", type=click.Path(path_type=Path))
@click.option("--out", "out_dir", type=click.Path(path_type=Path, file_okay=False), default=None,
              help="Output folder (default runs/<scenario>-<timestamp>/).")
@click.option("--realtime", is_flag=True, help="Pace frames to the wall clock and count overruns.")
@click.option("--duration", "duration_s", type=click.FloatRange(min=0.0, min_open=True), default=None,
              help="Override simulation.duration_s, s.")
def run(scenario_file: Path, out_dir: Path | None, realtime: bool, duration_s: float | None) -> None:
    """Run SCENARIO_FILE and write run.mcap and metrics.json."""
    from pilsim.runner import RunStatus, execute, prepare_run

    try:
        scenario = load_scenario(scenario_file)
        if duration_s is not None:
            simulation = scenario.simulation.model_copy(update={"duration_s": duration_s})
            scenario = scenario.model_copy(update={"simulation": simulation})
        prepared = prepare_run(scenario, scenario_file, realtime=realtime)
    except ConfigError as exc:
        raise _bad_input(str(exc)) from None
    try:
        out = out_dir or Path("runs") / f"{scenario.name}-{datetime.now():%Y%m%d-%H%M%S}"
        try:
            out.mkdir(parents=True, exist_ok=True)
            stream = (out / "run.mcap").open("wb")
        except OSError as exc:
            raise _bad_input(f"{out}: cannot write output: {exc.strerror or exc}") from None
        with stream:
            result = execute(prepared, stream, realtime=realtime)
    finally:
        prepared.close()
    metrics = {"scenario": scenario.name, "scenario_file": str(scenario_file), **result.as_dict()}
    metrics.update(_log_metrics(out / "run.mcap"))
    (out / "metrics.json").write_text(json.dumps(_finite(metrics), indent=2, allow_nan=False) + "\n")
    line = (
        f"{result.status.value}: {result.frames} frames, {result.sim_time_s:.1f} s simulated in "
        f"{result.wall_time_s:.2f} s ({result.realtime_factor:.1f}x real time) -> {out}"
    )
    if result.status is RunStatus.COMPLETED:
        click.echo(line)
        return
    click.echo(f"{line}\npil: {result.status.value}: {result.reason}: {result.detail}", err=True)
    code = EXIT_INTERRUPTED if result.status is RunStatus.INTERRUPTED else EXIT_FAILED
    raise click.exceptions.Exit(code)


def _finite(value):
    """The same data with NaN and infinities as null (JSON has no such numbers)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    return value


def _log_metrics(path: Path) -> dict:
    """Cue-fidelity and envelope metrics from the finished log (empty if it has too few frames)."""
    from pilsim.record import LogError, read_log
    from pilsim.report import run_metrics

    try:
        return run_metrics(read_log(path))
    except LogError as exc:
        return {"log_metrics_error": str(exc)}


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
