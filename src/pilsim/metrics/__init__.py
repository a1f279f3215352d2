"""Metrics of a finished run: cue fidelity, envelope use, interventions, task, Eq. 1 check.

Computed from a run's columns (the in-memory records of a run that just ended, or the records
read back from a log) with the domain packages' own functions; ``metrics.json`` follows
:func:`metrics_schema`.
"""

from pilsim.metrics.judge import (
    RunRecords,
    column_metrics,
    dumps,
    json_safe,
    log_metrics,
    require_topics,
    run_metrics,
    scenario_of,
)
from pilsim.metrics.schema import metrics_schema

__all__ = ["RunRecords", "column_metrics", "dumps", "json_safe", "log_metrics", "metrics_schema", "require_topics", "run_metrics", "scenario_of"]
