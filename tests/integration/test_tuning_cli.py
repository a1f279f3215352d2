"""``pil tune`` and ``pil omct``: outputs and exit codes (0 met, 1 not met, 2 bad input)."""

from __future__ import annotations

import csv
import json
import textwrap
import tomllib

import click
import pytest
from click.testing import CliRunner

from pilsim.cli.tune import omct, tune
from pilsim.scenario import load_scenario
from tests.conftest import EXPERIMENTS, write_measured_df


@pytest.fixture
def cli():
    # The lead registers the commands on ``pil``; here they hang on a group of their own.
    group = click.Group("pil")
    group.add_command(tune)
    group.add_command(omct)
    return lambda *args: CliRunner().invoke(group, [str(a) for a in args])


TUNE = """
name = "small"
[platform_df.sway]
kind = "measured"
path = "platform.json"
[[masks]]
channel = "sway"
f_min_hz = 1.0
f_max_hz = 3.0
magnitude_min = 0.8
magnitude_max = 1.2
phase_min_deg = -45.0
phase_max_deg = 45.0
points = "dense"
[[free]]
key = "sway.highpass.coefficients[0]"
low = 1.0
high = 60.0
[[free]]
key = "sway.highpass.coefficients[1]"
low = 1.0
high = 100.0
[optimiser]
max_iterations = 40
[envelope]
[[envelope.excitations]]
channel = "sway"
amplitude_mps2 = 1.0
harmonics = [5, 50]
[[references]]
name = "paper"
channel = "sway"
highpass = { gain = 2.8, coefficients = [23.31, 144.03, 32.0] }
"""


def _write(tmp_path, text, name="tune.toml", *, platform=None):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    if platform is not None:  # (f_n Hz, zeta, delay s) of the measured sway DF
        write_measured_df(tmp_path / "platform.json", {"sway": platform})
    return path


@pytest.mark.slow
def test_tune_writes_every_output_and_exits_0_when_met(cli, tmp_path):
    out = tmp_path / "out"
    result = cli("tune", _write(tmp_path, TUNE, platform=(8.0, 0.7, 0.0)), "--out", out)
    assert result.exit_code == 0, result.output
    assert "ok: all masks met" in result.output
    for name in ("tuned-cueing.toml", "summary.json", "margins.csv", "margins.md",
                 "envelope-usage.csv", "envelope-usage.md", "bode-sway.png"):
        assert (out / name).is_file(), name
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "ok" and summary["masks_met"] and summary["envelope_within"]
    # A measured DF is labelled as such everywhere, and the simulation cannot verify it.
    assert summary["platform_df"]["sway"]["kind"] == "measured"
    assert summary["platform_df"]["sway"]["label"].startswith("MEASURED DF of a real platform")
    assert summary["verification"] is None
    assert "MEASURED DF of a real platform" in (out / "tuned-cueing.toml").read_text().splitlines()[2]
    assert "MEASURED DF of a real platform" in (out / "fig19.md").read_text()
    assert set(summary["evaluations"]) == {"start", "tuned", "paper"}
    assert summary["filters"]["sway"]["paper"]["transfer_function"] == "2.8·s³/(s³ + 23.31s² + 144.03s + 32)"
    rows = list(csv.DictReader((out / "envelope-usage.csv").open()))
    assert {r["candidate"] for r in rows} == {"start", "tuned"} and len(rows) == 2 * 6 * 6
    # The tuned table pastes into a scenario as it is.
    scenario = _write(tmp_path, (EXPERIMENTS / "cruise-doublets.toml").read_text() + "\n"
                      + (out / "tuned-cueing.toml").read_text(), "pasted.toml")
    tuned = summary["filters"]["sway"]["tuned"]["denominator"][1:]
    assert list(load_scenario(scenario).cueing.sway.highpass.coefficients) == pytest.approx(tuned)
    assert tomllib.loads((out / "tuned-cueing.toml").read_text())["cueing"]["sway"]["highpass"]["order"] == 3


@pytest.mark.slow
def test_tune_exits_1_with_the_best_result_when_the_masks_cannot_be_met(cli, tmp_path):
    out = tmp_path / "out"
    result = cli("tune", _write(tmp_path, TUNE, platform=(1.0, 0.35, 0.034)), "--out", out)
    assert result.exit_code == 1, result.output
    assert "masks not met: cannot meet sway 1-3 Hz" in result.output
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "masks_not_met" and summary["optimisation"]["remaining_violation"] > 0
    assert (out / "tuned-cueing.toml").is_file()


def test_tune_exits_2_on_bad_input(cli, tmp_path):
    bad = TUNE.replace('key = "sway.highpass.coefficients[1]"', 'key = "sway.lowpass.gain"')
    result = cli("tune", _write(tmp_path, bad, platform=(8.0, 0.7, 0.0)), "--out", tmp_path / "out")
    assert result.exit_code == 2
    assert "free[1].key" in result.output and "does not exist" in result.output
    assert not (tmp_path / "out").exists()
    assert cli("tune", tmp_path / "missing.toml").exit_code == 2


@pytest.mark.slow
def test_omct_writes_its_table_and_plot(cli, tmp_path):
    config = _write(tmp_path, """
    [omct]
    tests = ["sway", "sway_to_roll", "yaw"]
    frequencies_radps = [1.0, 6.31]
    platform = "ideal"
    settle_s = 30.0
    """, "omct.toml")
    out = tmp_path / "omct"
    result = cli("omct", config, "--out", out)
    assert result.exit_code == 0, result.output
    rows = list(csv.DictReader((out / "omct.csv").open()))
    assert [r["test"] for r in rows] == ["sway", "sway", "sway_to_roll", "sway_to_roll", "yaw", "yaw"]
    assert rows[0]["unit"] == "(m/s²)/(m/s²)" and rows[2]["unit"] == "rad/(m/s²)"
    assert (out / "omct-bode.png").stat().st_size > 10_000
    data = json.loads((out / "omct.json").read_text())
    assert data["tests"]["yaw"]["input_unit"] == "deg"
    assert "f_y→φ" in (out / "omct.md").read_text()
    assert cli("omct", _write(tmp_path, "[omct]\nplatform = \"perfect\"\n", "bad.toml")).exit_code == 2
