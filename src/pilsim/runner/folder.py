"""A run into its folder: ``run.mcap`` and ``metrics.json``, the same for ``pil run`` and a batch worker.

``metrics.json`` is written once, atomically (a temporary file renamed into place), so a reader
never sees half of it and a killed run leaves no partial file.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from pilsim.files import atomic_write_text
from pilsim.metrics import column_metrics, dumps
from pilsim.runner.result import RunResult
from pilsim.runner.setup import execute, prepare_run
from pilsim.scenario.model import Scenario

__all__ = ["LOG_FILE", "METRICS_FILE", "atomic_write_text", "run_to_folder"]

LOG_FILE = "run.mcap"
METRICS_FILE = "metrics.json"


def run_to_folder(
    scenario: Scenario,
    scenario_path: Path,
    folder: Path,
    *,
    realtime: bool = False,
    extra: Callable[[], dict[str, Any]] | None = None,
    second_core: bool = True,
) -> tuple[RunResult, dict[str, Any]]:
    """Set up, run and judge a scenario into ``folder``; return the result and the metrics written.

    ``extra`` is called just before ``metrics.json`` is written and its entries join the metrics
    (a batch worker's section with the run's identity and elapsed time). ``second_core`` lets the
    run put its log writer in a child process and its motion chain on a second thread; a batch
    worker, one of a pool with a worker per core, runs all in its own thread instead (the same
    bytes either way).

    Raises
    ------
    ConfigError
        If the scenario cannot be set up (nothing is written then).
    OSError
        If the folder cannot be written.
    """
    prepared = prepare_run(scenario, scenario_path, realtime=realtime)
    with prepared:
        folder.mkdir(parents=True, exist_ok=True)
        with (folder / LOG_FILE).open("wb") as stream:
            result = execute(prepared, stream, forked=second_core, threaded=second_core)
    metrics: dict[str, Any] = {"scenario": scenario.name, "scenario_file": str(scenario_path), **result.as_dict()}
    # Judged from the run's own columns (nothing decoded); an interrupted or failed run on the
    # frames it did, so nothing computed is lost.
    metrics.update(column_metrics(result.columns, prepared.scenario))
    if extra is not None:
        metrics.update(extra())
    atomic_write_text(folder / METRICS_FILE, dumps(metrics))
    return result, metrics
