"""Shared test helpers."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
EXPERIMENTS = REPO / "experiments"


@pytest.fixture
def write_scenario(tmp_path: Path):
    """Write a scenario TOML into the test's folder and return its path."""

    def write(text: str, name: str = "scenario.toml") -> Path:
        path = tmp_path / name
        path.write_text(textwrap.dedent(text))
        return path

    return write


def run_scenario(path: Path):
    """Run a scenario file in process; return ``(RunLog, RunResult)``, the log at ``path.mcap``."""
    from pilsim.record import read_log
    from pilsim.runner import execute, prepare_run
    from pilsim.scenario import load_scenario

    log_path = path.with_suffix(".mcap")
    with prepare_run(load_scenario(path), path) as prepared, log_path.open("wb") as stream:
        result = execute(prepared, stream)
    return read_log(log_path), result
