"""``pil validate`` and ``pil run``."""

from __future__ import annotations

from pathlib import Path

import click

from pilsim.cli.common import EXIT_FAILED, EXIT_INTERRUPTED, bad_input, default_out_dir
from pilsim.errors import ConfigError

__all__ = ["compile_command", "compile_kernels", "run", "validate"]


def compile_kernels() -> None:
    """Build the run path's kernels ahead of time if this source tree has no build yet (once)."""
    from pilsim.aot import ensure_built

    ensure_built(echo=lambda text: click.echo(text, err=True))


@click.command("compile")
def compile_command() -> None:
    """Build the frame kernels ahead of time for this machine (pil run does it when needed)."""
    from pilsim.aot import aot_dir
    from pilsim.aot_build import build

    click.echo(f"compiling the frame kernels into {aot_dir()} ...", err=True)
    click.echo(build())


@click.command()
@click.argument("scenario_file", type=click.Path(path_type=Path))
def validate(scenario_file: Path) -> None:
    """Check SCENARIO_FILE (TOML) without running it: keys, types, ranges, aircraft."""
    from pilsim.flight.catalog import find_aircraft
    from pilsim.scenario import load_scenario

    try:
        scenario = load_scenario(scenario_file)
        source = find_aircraft(scenario, scenario_file)
    except ConfigError as exc:
        raise bad_input(str(exc)) from None
    where = "JSBSim" if source.shipped else str(source.xml_path.parent.parent)
    click.echo(
        f"{scenario_file}: ok: {scenario.name}, aircraft {source.name} ({where}), "
        f"{scenario.simulation.duration_s:g} s at {scenario.simulation.rate_hz:g} Hz, seed {scenario.simulation.seed}"
    )


@click.command()
@click.argument("scenario_file", type=click.Path(path_type=Path))
@click.option("--out", "out_dir", type=click.Path(path_type=Path, file_okay=False), default=None,
              help="Output folder (default runs/<scenario>-<timestamp>/).")
@click.option("--realtime", is_flag=True, help="Pace frames to the wall clock and count overruns.")
@click.option("--duration", "duration_s", type=click.FloatRange(min=0.0, min_open=True), default=None,
              help="Override simulation.duration_s, s.")
def run(scenario_file: Path, out_dir: Path | None, realtime: bool, duration_s: float | None) -> None:
    """Run SCENARIO_FILE and write run.mcap and metrics.json."""
    from pilsim.runner import RunStatus
    from pilsim.runner.folder import run_to_folder
    from pilsim.scenario import load_scenario

    try:
        scenario = load_scenario(scenario_file)
        if duration_s is not None:
            scenario = scenario.with_simulation(duration_s=duration_s)
        out = out_dir or default_out_dir(scenario.name)
        compile_kernels()
        result, _ = run_to_folder(scenario, scenario_file, out, realtime=realtime)
    except ConfigError as exc:
        raise bad_input(str(exc)) from None
    except OSError as exc:
        raise bad_input(f"{out}: cannot write output: {exc.strerror or exc}") from None
    line = (
        f"{result.status.value}: {result.frames} frames, {result.sim_time_s:.1f} s simulated in "
        f"{result.wall_time_s:.2f} s ({result.realtime_factor:.1f}x real time) -> {out}"
    )
    if result.status is RunStatus.COMPLETED:
        click.echo(line)
        return
    click.echo(f"{line}\npil: {result.status.value}: {result.reason}: {result.detail}", err=True)
    raise click.exceptions.Exit(EXIT_INTERRUPTED if result.status is RunStatus.INTERRUPTED else EXIT_FAILED)
