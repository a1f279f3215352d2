"""MCAP recorder: round trip, truncated files, foreign files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pilsim.record import LogError, McapRecorder, read_log
from pilsim.record import topics
from pilsim.scenario.record import Compression, RecordConfig
from pilsim.signals import AircraftMotion, Controls


def _motion(k: int) -> AircraftMotion:
    rng = np.random.default_rng(k)
    v = lambda: rng.normal(size=3)  # noqa: E731
    return AircraftMotion(
        time_s=k / 120.0, position_ned_m=v(), altitude_m=3048.0 + k, altitude_agl_m=3000.0, attitude_rad=v(),
        velocity_body_mps=v(), calibrated_airspeed_mps=128.6, alpha_rad=0.05, beta_rad=-0.001,
        f_cg_body_mps2=v(), omega_body_radps=v(), omega_dot_body_radps2=v(), r_pilot_body_m=v(),
        f_pilot_ref_body_mps2=v(),
    )


def _write(path: Path, n: int, config: RecordConfig = RecordConfig()) -> list[dict]:
    written = []
    with path.open("wb") as stream, McapRecorder(stream, config, library="test") as recorder:
        recorder.add_metadata("pilsim.run", {"seed": "7", "config": "{}"})
        for k in range(n):
            message = topics.aircraft_state_message(_motion(k))
            recorder.write(topics.AIRCRAFT_STATE.name, round(k * 1e9 / 120.0), message)
            recorder.write(topics.CONTROLS.name, round(k * 1e9 / 120.0), topics.controls_message(Controls(aileron=k * 1e-3), {"aileron": 0.0}))
            written.append(message)
    return written


@pytest.mark.parametrize("compression", list(Compression))
def test_round_trip_is_equal(tmp_path, compression):
    path = tmp_path / "run.mcap"
    written = _write(path, 500, RecordConfig(compression=compression))
    log = read_log(path)
    assert not log.truncated
    assert log.metadata["pilsim.run"] == {"seed": "7", "config": "{}"}
    read = [m for _, m in log.messages[topics.AIRCRAFT_STATE.name]]
    assert read == written  # floats survive JSON exactly (repr round trip)
    times = log.times_s(topics.AIRCRAFT_STATE.name)
    assert np.allclose(np.diff(times), 1 / 120.0, atol=2e-9)
    assert log.series(topics.CONTROLS.name, "input.aileron")[-1] == pytest.approx(0.499)
    assert log.series(topics.AIRCRAFT_STATE.name, "f_cg_body_mps2").shape == (500, 3)


def test_truncated_file_keeps_flushed_chunks(tmp_path):
    path = tmp_path / "run.mcap"
    _write(path, 2400, RecordConfig(chunk_size_bytes=4096, flush_interval_s=1.0))
    whole = path.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(whole[: int(len(whole) * 0.6)])
    log = read_log(cut)
    assert log.truncated
    n = len(log.messages[topics.AIRCRAFT_STATE.name])
    assert 600 < n < 2400
    assert log.metadata["pilsim.run"]["seed"] == "7"


def test_foreign_and_missing_files(tmp_path):
    with pytest.raises(LogError, match="cannot open"):
        read_log(tmp_path / "none.mcap")
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"this is not an mcap file at all" * 10)
    with pytest.raises(LogError, match="not"):
        read_log(junk)
    from mcap.writer import Writer

    other = tmp_path / "other.mcap"
    with other.open("wb") as stream:
        writer = Writer(stream)
        writer.start(profile="ros2", library="x")
        writer.finish()
    with pytest.raises(LogError, match="not a pilsim log"):
        read_log(other)


def test_unknown_topic_in_series(tmp_path):
    path = tmp_path / "run.mcap"
    _write(path, 3)
    with pytest.raises(LogError, match="no topic"):
        read_log(path).series("/no/such/topic", "pose")
