"""``pil batch``: local pool and Dask give one table, failures are recorded, runs resume."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from pilsim.batch.expand import expand_sweep
from pilsim.batch.local_backend import ProcessPoolBackend
from pilsim.batch.run import run_batch
from pilsim.batch.worker import write_record
from pilsim.cli.batch import batch
from pilsim.scenario.sweep import load_sweep
from tests.conftest import EXPERIMENTS, terminal_sigint

BASE = EXPERIMENTS / "wake-encounter.toml"
# zip: a normal run, one that does not trim (100 KCAS), one that diverges at once (speed below
# its envelope), another normal one; 2 s each without motion settling.
SWEEP = f"""
base = "{BASE}"
combine = "zip"
[overrides]
simulation.duration_s = 2.0
simulation.motion_settle_s = 0.0
[[parameters]]
key = "initial.calibrated_airspeed_kt"
values = [250.0, 100.0, 250.0, 240.0]
[[parameters]]
key = "envelope.min_calibrated_airspeed_kt"
values = [30.0, 30.0, 260.0, 30.0]
"""


def _invoke(*args: str):
    return CliRunner().invoke(batch, list(args), catch_exceptions=False)


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open() as handle:
        return list(csv.DictReader(handle))


def _mtimes(out: Path) -> dict[str, int]:
    return {p.parent.name: p.stat().st_mtime_ns for p in sorted(out.glob("runs/*/metrics.json"))}


@pytest.fixture(scope="module")
def local_batch(tmp_path_factory):
    """The sweep run once on the local pool: (sweep file, output folder, result)."""
    folder = tmp_path_factory.mktemp("batch")
    sweep = folder / "sweep.toml"
    sweep.write_text(SWEEP)
    out = folder / "local"
    result = _invoke(str(sweep), "--out", str(out), "--workers", "2")
    return sweep, out, result


@pytest.mark.slow
def test_table_has_one_row_per_run_and_failures_are_recorded(local_batch):
    sweep, out, result = local_batch
    assert result.exit_code == 1, result.output
    rows = _rows(out / "results.csv")
    assert [r["run_id"] for r in rows] == sorted(r["run_id"] for r in rows) and len(rows) == 4
    assert [r["status"] for r in rows] == ["completed", "failed", "diverged", "completed"]
    assert rows[1]["reason"] == "setup_failed" and "trim" in rows[1]["detail"]
    assert rows[2]["reason"] == "airspeed_envelope"
    first = rows[0]
    assert first["initial.calibrated_airspeed_kt"] == "250.0" and first["seed"] == "1"
    assert first["frames"] == "240"
    for column in ("task.peak_bank_deg", "envelope.max_usage", "cue_fidelity.overall.false_cue_duration_s"):
        assert float(first[column]) >= 0.0
    # Wall-clock figures live in timings.csv only.
    assert not any(c in rows[0] for c in ("wall_time_s", "realtime_factor"))
    timings = _rows(out / "timings.csv")
    assert [t["run_id"] for t in timings] == [r["run_id"] for r in rows]
    assert float(timings[0]["realtime_factor"]) > 0.0
    summary = (out / "summary.md").read_text()
    assert "| completed | 2 |" in summary and "| failed | 1 |" in summary and "| diverged | 1 |" in summary
    metrics = json.loads((out / "runs" / first["run_id"] / "metrics.json").read_text())
    assert metrics["batch"]["parameters"]["initial.calibrated_airspeed_kt"] == 250.0
    assert metrics["status"] == "completed" and "cue_fidelity" in metrics
    assert "2 completed, 1 diverged, 1 failed" in result.output


@pytest.mark.slow
def test_every_record_follows_the_metrics_schema(local_batch):
    jsonschema = pytest.importorskip("jsonschema")
    from pilsim.metrics.schema import metrics_schema

    _, out, _ = local_batch
    records = sorted(out.glob("runs/*/metrics.json"))
    assert len(records) == 4
    for path in records:
        jsonschema.validate(json.loads(path.read_text()), metrics_schema())


@pytest.mark.slow
def test_rerun_skips_finished_runs_and_redoes_failed_and_deleted_ones(local_batch):
    sweep, out, _ = local_batch
    table = (out / "results.csv").read_bytes()
    ids = [r["run_id"] for r in _rows(out / "results.csv")]
    before = _mtimes(out)
    deleted = ids[3]
    (out / "runs" / deleted / "metrics.json").unlink()
    result = _invoke(str(sweep), "--out", str(out), "--workers", "2")
    assert result.exit_code == 1, result.output
    after = _mtimes(out)
    # Completed and diverged runs are results: kept. The failed one and the deleted one are redone.
    assert after[ids[0]] == before[ids[0]] and after[ids[2]] == before[ids[2]]
    assert after[ids[1]] != before[ids[1]]
    assert deleted in after
    assert "2 finished earlier, 2 run now" in result.output
    # Same runs, same results: the table is byte-identical.
    assert (out / "results.csv").read_bytes() == table


@pytest.mark.slow
def test_dask_local_cluster_gives_the_identical_table(local_batch, tmp_path):
    pytest.importorskip("distributed")
    sweep, out, _ = local_batch
    result = _invoke(str(sweep), "--out", str(tmp_path / "dask"), "--dask-local", "--workers", "2")
    assert result.exit_code == 1, result.output
    assert (tmp_path / "dask" / "results.csv").read_bytes() == (out / "results.csv").read_bytes()


@pytest.mark.slow
def test_unreachable_scheduler_is_bad_input_before_any_run(local_batch, tmp_path):
    pytest.importorskip("distributed")
    sweep, _, _ = local_batch
    out = tmp_path / "none"
    result = _invoke(str(sweep), "--out", str(out), "--dask-scheduler", "tcp://127.0.0.1:9", "--dask-timeout", "1")
    assert result.exit_code == 2
    assert "cannot reach the Dask scheduler at tcp://127.0.0.1:9" in result.output
    assert not (out / "runs").exists()


def test_bad_sweep_key_is_exit_2_naming_it(tmp_path):
    sweep = tmp_path / "bad.toml"
    sweep.write_text(SWEEP.replace('key = "envelope.min_calibrated_airspeed_kt"', 'key = "envelope.min_cas_kt"'))
    result = _invoke(str(sweep), "--out", str(tmp_path / "out"))
    assert result.exit_code == 2
    assert "bad.toml: parameters[1] (envelope.min_cas_kt = 30.0)" in result.output
    assert "envelope.min_cas_kt: unknown key" in result.output
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_ctrl_c_keeps_finished_runs_and_the_rerun_does_only_the_rest(tmp_path):
    sweep = tmp_path / "long.toml"
    sweep.write_text(textwrap.dedent(f"""
        base = "{BASE}"
        repeats = 4
        [overrides]
        simulation.duration_s = 5.0
        simulation.motion_settle_s = 0.0
    """))
    out = tmp_path / "out"
    command = [sys.executable, "-c", "from pilsim.cli.batch import batch; batch()", str(sweep),
               "--out", str(out), "--workers", "1"]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               preexec_fn=terminal_sigint)
    deadline = time.monotonic() + 60.0
    while not list(out.glob("runs/*/metrics.json")) and time.monotonic() < deadline:
        time.sleep(0.05)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130, err
    finished = {r["run_id"] for r in _rows(out / "results.csv") if r["status"] == "completed"}
    assert 1 <= len(finished) < 4, err
    before = _mtimes(out)
    result = _invoke(str(sweep), "--out", str(out), "--workers", "2")
    assert result.exit_code == 0, result.output
    after = _mtimes(out)
    assert all(after[run] == before[run] for run in finished)
    assert len(after) == 4 and [r["status"] for r in _rows(out / "results.csv")] == ["completed"] * 4


def _crash_on_second_run(spec, out_dir):
    # Stands in for a run whose worker dies (a segfault in native code): the process just ends.
    if spec.index == 1:
        os._exit(3)
    return write_record(spec, out_dir, {"status": "completed", "frames": 1}, elapsed_s=0.0, worker="test")


@pytest.mark.slow
def test_a_dying_worker_fails_its_run_only(local_batch, tmp_path):
    sweep, _, _ = local_batch
    plan = expand_sweep(load_sweep(sweep))
    with ProcessPoolBackend(2, run=_crash_on_second_run) as backend:
        outcome = run_batch(plan, tmp_path / "crash", backend)
    rows = _rows(tmp_path / "crash" / "results.csv")
    assert [r["status"] for r in rows] == ["completed", "failed", "completed", "completed"]
    assert rows[1]["reason"] == "worker_crashed"
    assert outcome.statuses == {"completed": 3, "failed": 1}


def _complete(spec, out_dir):
    return write_record(spec, out_dir, {"status": "completed", "frames": 1}, elapsed_s=0.0, worker="test")


@pytest.mark.slow
def test_a_pool_that_breaks_between_two_runs_is_renewed(local_batch, tmp_path):
    # A worker that dies after the last results came in makes the next submit raise at once.
    from concurrent.futures.process import BrokenProcessPool

    sweep, _, _ = local_batch
    plan = expand_sweep(load_sweep(sweep))
    with ProcessPoolBackend(2, run=_complete) as backend:
        real, calls = backend._pool.submit, []

        def breaking(*args, **kwargs):
            calls.append(1)
            if len(calls) == 3:
                raise BrokenProcessPool("a child process terminated abruptly")
            return real(*args, **kwargs)

        backend._pool.submit = breaking
        outcome = run_batch(plan, tmp_path / "renewed", backend)
    assert outcome.statuses == {"completed": 4}
    assert [r["status"] for r in _rows(tmp_path / "renewed" / "results.csv")] == ["completed"] * 4
