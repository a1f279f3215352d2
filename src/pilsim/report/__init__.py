"""Reports that read finished logs only: run metrics, plots, HTML."""

from pilsim.report.metrics_schema import metrics_schema
from pilsim.report.run_metrics import dumps, json_safe, log_metrics, require_topics, run_metrics, scenario_of

__all__ = ["dumps", "json_safe", "log_metrics", "metrics_schema", "require_topics", "run_metrics", "scenario_of"]
