"""The self-contained HTML cue-fidelity report of one run.

One page, no external resources and no JavaScript: plots are embedded as base64 PNG, styles are
inline, the configuration sits in ``<details>`` blocks. The page reads a finished (or truncated)
log only; the numbers come from :func:`pilsim.metrics.run_metrics`, the curves from
:mod:`pilsim.report.data`, the colours from :mod:`pilsim.report.rules`.
"""

from __future__ import annotations

import base64
import html
import io
import json
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure

from pilsim.record import RunLog
from pilsim.report import plots
from pilsim.report.data import ReportData, report_data
from pilsim.report.rules import Grade, worst
from pilsim.metrics.judge import run_metrics, scenario_of
from pilsim.report.tables import (
    Table,
    actuator_table,
    cue_table,
    envelope_table,
    overall_table,
    rules_table,
    safety_table,
    tilt_table,
)
from pilsim.scenario.model import Scenario

__all__ = ["STYLE", "figure_block", "render_report", "write_report"]

_PNG_DPI = 110
_NAV = ("<nav><a href='#cues'>Cues</a><a href='#tilt'>Tilt</a><a href='#platform'>Platform</a>"
        "<a href='#context'>Context</a><a href='#rules'>Rules</a><a href='#config'>Configuration</a></nav>")
_REQUIRED_METRICS = ("cue_fidelity", "tilt", "envelope", "safety_interventions")
STYLE = """
body{font:14px/1.45 system-ui,-apple-system,"Segoe UI",Roboto,"DejaVu Sans",sans-serif;
 color:#1d1d1f;background:#f4f5f7;margin:0}
main{max-width:1200px;margin:0 auto;padding:24px 28px 60px;background:#fff}
h1{font-size:24px;margin:0 0 4px}h2{font-size:19px;margin:34px 0 10px;padding-bottom:4px;
 border-bottom:2px solid #e3e5e8}
.sub{color:#555;margin:0 0 16px}
.status{display:inline-block;padding:2px 10px;border-radius:12px;font-size:13px;font-weight:600;
 vertical-align:middle;margin-left:8px}
.s-ok{background:#dff3e0;color:#1e6b2a}.s-bad{background:#f9d6d5;color:#8e1b16}
.summary{display:grid;grid-template-columns:repeat(auto-fill,minmax(210px,1fr));gap:8px 18px;
 background:#f7f8fa;border:1px solid #e3e5e8;border-radius:8px;padding:14px 18px}
.summary div{display:flex;flex-direction:column}.summary b{font-size:12px;color:#666;
 font-weight:500;text-transform:uppercase;letter-spacing:.03em}.summary span{font-size:15px}
.warning{background:#fff3c4;border:1px solid #e0b400;border-left:6px solid #e0b400;
 border-radius:6px;padding:10px 14px;margin:14px 0}
table{border-collapse:collapse;margin:10px 0 18px;font-size:13px;width:100%}
caption{text-align:left;font-weight:600;padding:4px 0;color:#333}
th,td{border:1px solid #dfe1e5;padding:4px 7px;text-align:right;white-space:nowrap}
thead th{background:#eef0f3;text-align:center;white-space:normal}
tbody th{text-align:left;background:#fafbfc}
.g-pass{background:#dff3e0}.g-warn{background:#fff0b8}.g-fail{background:#f9d0ce}
.g-na{color:#888}span.g-na{background:#eee}.tag{font-size:10px;text-transform:uppercase;color:#555;margin-left:3px}
.rules td{white-space:normal;text-align:left}.rules td[class^="g-"]{white-space:nowrap}
.key span{display:inline-block;padding:1px 8px;margin-right:6px;border-radius:4px;font-size:12px}
figure{margin:14px 0 26px}figure img{width:100%;height:auto;border:1px solid #eee}
figcaption{color:#555;font-size:13px;margin-top:4px}
details{margin:8px 0;border:1px solid #e3e5e8;border-radius:6px;padding:6px 12px}
summary{cursor:pointer;font-weight:600}
pre{background:#f7f8fa;padding:10px;overflow:auto;max-height:640px;font-size:12px}
nav a{margin-right:14px}
.versions{width:auto}.versions td{text-align:left}
"""


def _png_data_uri(fig: Figure) -> str:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=_PNG_DPI, facecolor="white")
    return "data:image/png;base64," + base64.b64encode(buffer.getvalue()).decode("ascii")


def figure_block(fig: Figure, alt: str, caption: str) -> str:
    """A ``<figure>`` with ``fig`` embedded as a PNG data URI."""
    return (f'<figure><img alt="{html.escape(alt)}" src="{_png_data_uri(fig)}">'
            f"<figcaption>{caption}</figcaption></figure>")


def _run_status(log: RunLog, data: ReportData, run_info: Mapping[str, Any] | None) -> tuple[str, bool]:
    """Status text and whether it is a normal completion."""
    if run_info and "status" in run_info:
        status = str(run_info["status"])
        extra = " — ".join(str(run_info[k]) for k in ("reason", "detail") if run_info.get(k))
        return (f"{status} ({extra})" if extra else status), status == "completed"
    if log.truncated:
        return "truncated log", False
    if data.frames < data.expected_frames:
        return "ended early", False
    return "completed", True


def _summary(log: RunLog, scenario: Scenario, data: ReportData, metrics: Mapping[str, Any],
             status: str, verdict: Grade, grades: list[Grade]) -> str:
    sim = scenario.simulation
    counts = ", ".join(f"{grades.count(g)} {g.value}" for g in (Grade.PASS, Grade.WARN, Grade.FAIL))
    duration_s = data.frames * sim.dt_s
    items = {
        "run status": status,
        "cue-fidelity verdict": f"{verdict.value.upper()} ({counts})",
        "simulated time": f"{duration_s:.2f} s of {sim.duration_s:g} s",
        "frames analysed": f"{data.frames} of {data.expected_frames} at {sim.rate_hz:g} Hz",
        "aircraft": scenario.aircraft.name,
        "pilot": scenario.pilot.kind,
        "perception model": f"{metrics['cue_fidelity']['model']} "
                            f"(×{metrics['cue_fidelity']['multiple_stimuli_factor']:g} thresholds)",
        "seed": log.metadata.get("pilsim.run", {}).get("seed", "not recorded"),
    }
    cells = "".join(f"<div><b>{html.escape(k)}</b><span>{html.escape(str(v))}</span></div>"
                    for k, v in items.items())
    warnings = []
    if log.truncated:
        warnings.append("<b>Truncated log.</b> The file ends before its MCAP footer (the run was "
                        f"killed, or is still writing); this report covers the {data.frames} complete frames "
                        f"({duration_s:.2f} s) it still holds.")
    elif data.frames < data.expected_frames:
        warnings.append(f"<b>Short run.</b> The log holds {data.frames} of the "
                        f"{data.expected_frames} frames the scenario asks for.")
    key = ("<p class='key'>Cell colours: <span class='g-pass'>pass</span><span class='g-warn'>warn"
           "</span><span class='g-fail'>fail</span><span class='g-na'>n/a</span> — rules in "
           "<a href='#rules'>How cells are graded</a>.</p>")
    return (f'<section class="summary">{cells}</section>'
            + "".join(f'<div class="warning">{w}</div>' for w in warnings) + key)


def _configuration(log: RunLog, metrics: Mapping[str, Any]) -> str:
    run = log.metadata.get("pilsim.run", {})
    blocks = []
    for key, title in (("config", "Scenario: fully resolved configuration"),
                       ("platform_joints", "Platform joint coordinates")):
        if key in run:
            text = json.dumps(json.loads(run[key]), indent=2, sort_keys=True)
            blocks.append(f"<details><summary>{title}</summary><pre>{html.escape(text)}</pre></details>")
    raw = json.dumps(metrics, indent=2)
    blocks.append(f"<details><summary>All metrics (JSON)</summary><pre>{html.escape(raw)}</pre></details>")
    versions = json.loads(run["versions"]) if "versions" in run else {}
    rows = "".join(f"<tr><th>{html.escape(k)}</th><td>{html.escape(str(v))}</td></tr>"
                   for k, v in sorted(versions.items()))
    table = (f"<table class='versions'><caption>Package versions</caption><tbody>{rows}</tbody></table>"
             if rows else "<p>Package versions: not recorded in the log.</p>")
    return "".join(blocks) + table


def _section(anchor: str, title: str, *parts: str) -> str:
    return f'<h2 id="{anchor}">{html.escape(title)}</h2>' + "".join(parts)


def _check_metrics(metrics: Mapping[str, Any]) -> None:
    missing = [k for k in _REQUIRED_METRICS if k not in metrics]
    if missing:
        raise ValueError(f"metrics lacks {', '.join(missing)}; pass the dict of run_metrics(log)")


def render_report(log: RunLog, metrics: Mapping[str, Any] | None = None, *,
                  run_info: Mapping[str, Any] | None = None) -> str:
    """Build the HTML report page of a run.

    Parameters
    ----------
    log : RunLog
        A finished or truncated pilsim log with the perception, cueing and platform topics.
    metrics : mapping, optional
        The dict of :func:`pilsim.metrics.run_metrics` for this log; computed when omitted.
    run_info : mapping, optional
        The run summary of ``metrics.json`` (``status``, ``reason``, ``detail``); without it
        the status is inferred from the log (completed, ended early, truncated).

    Returns
    -------
    str
        A complete, self-contained HTML document.

    Raises
    ------
    pilsim.record.LogError
        The log lacks a required topic (named in the message) or its configuration.
    ValueError
        ``metrics`` is not a run-metrics dict.
    """
    metrics = run_metrics(log) if metrics is None else metrics
    _check_metrics(metrics)
    scenario = scenario_of(log)
    data = report_data(log, scenario)
    status, normal = _run_status(log, data, run_info)
    cue, overall = cue_table(metrics["cue_fidelity"]), overall_table(metrics["cue_fidelity"])
    tilt = tilt_table(metrics["tilt"])
    envelope = envelope_table(metrics["envelope"])
    actuators = actuator_table(metrics["envelope"])
    safety = safety_table(metrics["safety_interventions"])
    tables: list[Table] = [cue, overall, tilt, envelope, actuators, safety]
    grades = [g for t in tables for g in t.grades if g is not Grade.NA]
    verdict = worst(grades)

    def fig(make: Callable[[ReportData], Figure], alt: str, caption: str) -> str:
        return figure_block(make(data), alt, caption)

    context = _section("context", "Aircraft and pilot", (
        "<p>The log lacks the aircraft-state or pilot-controls topic; no context plot.</p>"
        if data.context is None else
        fig(plots.context_figure, "aircraft attitude, rates and pilot inputs",
            "Aircraft attitude, body rates and pilot inputs, for context.")))
    title = f"Cue-fidelity report — {scenario.name}"
    body = "".join([
        (f"<h1>{html.escape(title)}<span class='status {'s-ok' if normal else 's-bad'}'>"
         f"{html.escape(status)}</span></h1>"),
        f"<p class='sub'>{html.escape(scenario.description)}</p>" if scenario.description else "",
        _summary(log, scenario, data, metrics, status, verdict, grades),
        _NAV,
        _section("cues", "Perceived cues: aircraft against simulator", cue.html, overall.html,
                 fig(plots.specific_force_figure, "perceived specific force per axis",
                     "Perceived specific force, change from each stream's trim value. Grey band: "
                     "± threshold; red: false cue; yellow: missing cue."),
                 fig(plots.angular_rate_figure, "perceived angular rate per axis",
                     "Perceived angular rate (semicircular-canal model output).")),
        _section("tilt", "Tilt coordination", tilt.html,
                 fig(plots.tilt_figure, "tilt angle and rate",
                     "Tilt-coordination angles and their rate against the rotational threshold.")),
        _section("platform", "Platform envelope", envelope.html,
                 fig(plots.pose_figure, "platform pose against limits",
                     "Platform pose per DOF; red: excursion limit; dashed orange: 70 % (paper §4.2)."),
                 actuators.html,
                 fig(plots.stroke_figure, "actuator stroke usage",
                     "Stroke usage per leg: 0 at the neutral length, ±1 at the stroke ends."),
                 safety.html),
        context,
        _section("rules", "How cells are graded", f"<div class='rules'>{rules_table()}</div>"),
        _section("config", "Configuration and provenance", _configuration(log, metrics)),
    ])
    return ("<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
            f"<meta name='viewport' content='width=device-width, initial-scale=1'>"
            f"<title>{html.escape(title)}</title><style>{STYLE}</style></head>"
            f"<body><main>{body}</main></body></html>\n")


def write_report(log: RunLog, out_path: Path, *, metrics: Mapping[str, Any] | None = None,
                 run_info: Mapping[str, Any] | None = None) -> Path:
    """Render the report of ``log`` (see :func:`render_report`) and write it to ``out_path``.

    Returns
    -------
    Path
        ``out_path``.
    """
    text = render_report(log, metrics, run_info=run_info)
    out_path = Path(out_path)
    out_path.write_text(text, encoding="utf-8")
    return out_path

