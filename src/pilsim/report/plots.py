"""Figures of the cue-fidelity report: drawing only, from a :class:`~pilsim.report.data.ReportData`.

Every function takes the prepared data and returns a :class:`matplotlib.figure.Figure` on its own
Agg canvas: no pyplot, no GUI backend, no change to matplotlib's global rcParams (styling is set
on each figure and axes). Rendering to PNG is the caller's job.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from pilsim.report.data import CONTROL_NAMES, DOF_NAMES, CueAxisTrace, ReportData

__all__ = [
    "angular_rate_figure",
    "context_figure",
    "pose_figure",
    "specific_force_figure",
    "stroke_figure",
    "tilt_figure",
]

_WIDTH_IN = 10.5
_AIRCRAFT = "#222222"
_SIMULATOR = "#1f77b4"
_BAND = "#e6e6e6"
_FALSE = "#d62728"
_MISSING = "#f0a500"
_LIMIT = "#c0392b"
_RECOMMENDED = "#e67e22"
_LABEL_PT = 9.5


def _figure(height_in: float, nrows: int, ncols: int = 1, **subplot_kw: object) -> tuple[Figure, np.ndarray]:
    fig = Figure(figsize=(_WIDTH_IN, height_in), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, squeeze=False, **subplot_kw)
    for ax in axes.flat:
        ax.grid(True, color="#dddddd", linewidth=0.6)
        ax.set_axisbelow(True)
        ax.tick_params(labelsize=8.5)
        ax.spines[["top", "right"]].set_visible(False)
    return fig, axes


def _title(fig: Figure, text: str) -> None:
    fig.suptitle(text, fontsize=12, fontweight="bold", x=0.01, ha="left")


def _spans(ax: Axes, spans_s: np.ndarray, color: str, alpha: float) -> None:
    if len(spans_s):
        bars = [(float(a), float(b - a)) for a, b in spans_s]
        # Axis-fraction y, so the span covers the full height whatever the data limits.
        ax.broken_barh(bars, (0.0, 1.0), transform=ax.get_xaxis_transform(), color=color,
                       alpha=alpha, linewidth=0)


def _corner(ax: Axes, text: str) -> None:
    ax.text(1.0, 1.01, text, transform=ax.transAxes, ha="right", va="bottom", fontsize=8.5,
            color="#444444")


def _cue_figure(time_s: np.ndarray, traces: Sequence[CueAxisTrace], title: str) -> Figure:
    fig, axes = _figure(2.35 * len(traces) + 0.7, len(traces), 1, sharex=True)
    for ax, trace in zip(axes[:, 0], traces, strict=True):
        ax.axhspan(-trace.threshold, trace.threshold, color=_BAND, linewidth=0)
        _spans(ax, trace.false_spans_s, _FALSE, 0.22)
        _spans(ax, trace.missing_spans_s, _MISSING, 0.28)
        ax.plot(time_s, trace.aircraft, color=_AIRCRAFT, linewidth=1.1)
        ax.plot(time_s, trace.simulator, color=_SIMULATOR, linewidth=1.1)
        ax.set_ylabel(f"{trace.label}\n[{trace.unit}]", fontsize=_LABEL_PT)
        false_s = float(np.sum(np.diff(trace.false_spans_s, axis=1)))
        missing_s = float(np.sum(np.diff(trace.missing_spans_s, axis=1)))
        _corner(ax, f"threshold ±{trace.threshold:.3g} {trace.unit}   "
                    f"false {false_s:.2f} s   missing {missing_s:.2f} s")
    axes[-1, 0].set_xlabel("time [s]", fontsize=_LABEL_PT)
    axes[-1, 0].set_xlim(time_s[0], time_s[-1])
    handles = [
        Line2D([], [], color=_AIRCRAFT, linewidth=1.5, label="aircraft (perceived)"),
        Line2D([], [], color=_SIMULATOR, linewidth=1.5, label="simulator (perceived)"),
        Patch(color=_BAND, label="± perception threshold"),
        Patch(color=_FALSE, alpha=0.35, label="false cue"),
        Patch(color=_MISSING, alpha=0.45, label="missing cue"),
    ]
    fig.legend(handles=handles, loc="outside lower center", ncols=5, fontsize=9, frameon=False)
    _title(fig, title)
    return fig


def specific_force_figure(data: ReportData) -> Figure:
    """Perceived specific-force change from trim, aircraft vs simulator, body x, y, z."""
    traces = [c for c in data.cues if c.unit == "m/s²"]
    return _cue_figure(data.time_s, traces, "Perceived specific force (change from trim)")


def angular_rate_figure(data: ReportData) -> Figure:
    """Perceived angular rate, aircraft vs simulator, roll, pitch, yaw."""
    traces = [c for c in data.cues if c.unit == "deg/s"]
    return _cue_figure(data.time_s, traces, "Perceived angular rate")


def _limit_lines(ax: Axes, limit: float, recommended: float) -> None:
    for sign in (-1.0, 1.0):
        ax.axhline(sign * limit, color=_LIMIT, linewidth=1.2)
        ax.axhline(sign * recommended * limit, color=_RECOMMENDED, linewidth=1.0, linestyle="--")
    # The band between the recommended and the physical limit is where the report warns.
    ax.axhspan(recommended * limit, limit, color=_RECOMMENDED, alpha=0.08, linewidth=0)
    ax.axhspan(-limit, -recommended * limit, color=_RECOMMENDED, alpha=0.08, linewidth=0)
    ax.set_ylim(-1.12 * limit, 1.12 * limit)


def pose_figure(data: ReportData) -> Figure:
    """Platform pose per DOF (actual and commanded) inside its ± excursion limits."""
    pose = data.pose
    fig, axes = _figure(7.2, 3, 2, sharex=True)
    units = ("m", "m", "m", "deg", "deg", "deg")
    for i, name in enumerate(DOF_NAMES):
        ax = axes[i % 3, i // 3]
        _limit_lines(ax, float(pose.limit[i]), pose.recommended_usage)
        ax.plot(data.time_s, pose.pose_cmd[:, i], color="#888888", linewidth=0.9, linestyle=":")
        ax.plot(data.time_s, pose.pose[:, i], color=_SIMULATOR, linewidth=1.1)
        ax.set_ylabel(f"{name} [{units[i]}]", fontsize=_LABEL_PT)
        peak = float(np.max(np.abs(pose.pose[:, i]))) / float(pose.limit[i])
        _corner(ax, f"limit ±{pose.limit[i]:.3g} {units[i]}   peak {100.0 * peak:.1f} %")
    for ax in axes[-1]:
        ax.set_xlabel("time [s]", fontsize=_LABEL_PT)
        ax.set_xlim(data.time_s[0], data.time_s[-1])
    handles = [
        Line2D([], [], color=_SIMULATOR, linewidth=1.5, label="actual pose"),
        Line2D([], [], color="#888888", linewidth=1.2, linestyle=":", label="motion-cueing command"),
        Line2D([], [], color=_LIMIT, linewidth=1.2, label="excursion limit"),
        Line2D([], [], color=_RECOMMENDED, linewidth=1.0, linestyle="--",
               label=f"{100 * pose.recommended_usage:.0f} % of limit (paper §4.2)"),
    ]
    fig.legend(handles=handles, loc="outside lower center", ncols=4, fontsize=9, frameon=False)
    _title(fig, "Platform pose against excursion limits")
    return fig


def stroke_figure(data: ReportData) -> Figure:
    """Signed stroke usage of each actuator with the recommended and the physical limit."""
    fig, axes = _figure(3.9, 1, 1)
    ax = axes[0, 0]
    _limit_lines(ax, 1.0, data.pose.recommended_usage)
    for leg in range(data.stroke_usage.shape[1]):
        ax.plot(data.time_s, data.stroke_usage[:, leg], linewidth=1.0, color=f"C{leg}",
                label=f"leg {leg + 1}")
    ax.set_ylim(-1.1, 1.1)
    ax.set_ylabel("stroke usage [-]\n(+ extended, − retracted)", fontsize=_LABEL_PT)
    ax.set_xlabel("time [s]", fontsize=_LABEL_PT)
    ax.set_xlim(data.time_s[0], data.time_s[-1])
    peak = float(np.max(np.abs(data.stroke_usage)))
    _corner(ax, f"peak {100.0 * peak:.1f} % of stroke   dashed: "
                f"{100 * data.pose.recommended_usage:.0f} %   solid: stroke end")
    fig.legend(loc="outside lower center", ncols=6, fontsize=9, frameon=False)
    _title(fig, "Actuator stroke usage")
    return fig


def tilt_figure(data: ReportData) -> Figure:
    """Tilt-coordination angle (top) and rate against the perception threshold (bottom)."""
    tilt = data.tilt
    fig, axes = _figure(5.0, 2, 2, sharex=True)
    for j, name in enumerate(("roll", "pitch")):
        top, bottom = axes[0, j], axes[1, j]
        top.plot(data.time_s, tilt.angle_deg[:, j], color=_SIMULATOR, linewidth=1.1)
        top.set_ylabel(f"{name} tilt [deg]", fontsize=_LABEL_PT)
        _corner(top, f"peak {np.max(np.abs(tilt.angle_deg[:, j])):.2f} deg")
        thr = float(tilt.rate_threshold_degps[j])
        bottom.axhspan(-thr, thr, color=_BAND, linewidth=0)
        _spans(bottom, tilt.above_spans_s[j], _FALSE, 0.25)
        bottom.plot(data.time_s, tilt.rate_degps[:, j], color=_SIMULATOR, linewidth=1.1)
        peak = float(np.max(np.abs(tilt.rate_degps[:, j])))
        span = max(1.15 * peak, 1.3 * thr)
        bottom.set_ylim(-span, span)
        bottom.set_ylabel(f"{name} tilt rate [deg/s]", fontsize=_LABEL_PT)
        bottom.set_xlabel("time [s]", fontsize=_LABEL_PT)
        bottom.set_xlim(data.time_s[0], data.time_s[-1])
        _corner(bottom, f"peak {peak:.2f} deg/s = {100.0 * peak / thr:.0f} % of threshold ±{thr:.2g}")
    handles = [
        Line2D([], [], color=_SIMULATOR, linewidth=1.5, label="tilt coordination"),
        Patch(color=_BAND, label="± rotational perception threshold"),
        Patch(color=_FALSE, alpha=0.35, label="rate above threshold"),
    ]
    fig.legend(handles=handles, loc="outside lower center", ncols=3, fontsize=9, frameon=False)
    _title(fig, "Tilt coordination")
    return fig


def context_figure(data: ReportData) -> Figure:
    """Aircraft attitude, body rates and pilot inputs; requires ``data.context``."""
    if data.context is None:
        raise ValueError("the report data holds no aircraft/pilot context (topics missing)")
    ctx = data.context
    fig, axes = _figure(6.6, 3, 1, sharex=True)
    rows = (
        (ctx.attitude_deg, ("roll φ", "pitch θ", "heading change Δψ"), "attitude [deg]"),
        (ctx.omega_degps, ("p", "q", "r"), "body rate [deg/s]"),
        (ctx.controls, CONTROL_NAMES, "pilot input\n(offset from trim) [-]"),
    )
    for ax, (values, names, ylabel) in zip(axes[:, 0], rows, strict=True):
        for k, name in enumerate(names):
            ax.plot(data.time_s, values[:, k], linewidth=1.0, color=f"C{k}", label=name)
        ax.set_ylabel(ylabel, fontsize=_LABEL_PT)
        ax.legend(loc="upper right", ncols=len(names), fontsize=8.5, framealpha=0.85)
    axes[-1, 0].set_xlabel("time [s]", fontsize=_LABEL_PT)
    axes[-1, 0].set_xlim(data.time_s[0], data.time_s[-1])
    _title(fig, "Aircraft motion and pilot inputs (context)")
    return fig
