"""Cue-fidelity metrics: how well the simulator's perceived motion matches the aircraft's.

Inputs are the perceived outputs of two :class:`~pilsim.perception.VestibularModel` instances
(aircraft and simulator motion at the pilot), sampled on one uniform time grid.

Specific force is compared as the change from the trimmed state. The otolith output contains the
perceived gravity (about -0.5 g on z with the default normalisation), and thresholds apply to
changes, so from each stream's perceived specific force its own trimmed perceived value is
subtracted: by default the stream's first sample, which is exact when the model was
:meth:`~pilsim.perception.VestibularModel.reset` to the steady state of that sample (the model is
linear, so this equals the perception of f - f0). Each stream has its own reference because the
aircraft trims with a pitch attitude that tilts gravity in body axes while the cabin may sit
level; the steady part of that difference is not a motion cue. Pass ``f_hat_ref_mps2`` when the
series does not start in steady state (e.g. :attr:`VestibularModel.reference_output`). Perceived
angular rate is compared as it is: every canal model has zero steady-state gain.

The keys of the returned dict and their meaning are in :func:`pilsim.perception.schema
.cue_fidelity_schema`; the false/missing cue rules are in :mod:`pilsim.perception.events`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pilsim.perception.correlation import LagEstimate, estimate_lag, pearson, regression_gain
from pilsim.perception.events import (
    CueEvents,
    events_from_mask,
    false_cue_mask,
    missing_cue_mask,
)
from pilsim.perception.schema import AXES, LINEAR_AXES, SCHEMA_ID, SCHEMA_VERSION
from pilsim.scenario.perception import PerceptionConfig

# Below this fraction of the threshold a standard deviation counts as "no motion": a correlation
# or slope of rounding noise means nothing.
_NO_MOTION_FRACTION = 1e-9


def _uniform_dt(time_s: np.ndarray) -> float:
    t = np.asarray(time_s, dtype=float)
    if t.ndim != 1 or t.size < 4:
        raise ValueError(f"time_s must have shape (N,) with N >= 4, got {t.shape}")
    step = np.diff(t)
    dt = (t[-1] - t[0]) / (t.size - 1)
    # Log times are integer nanoseconds, so 1/120 s steps jitter by a nanosecond; anything
    # beyond a permille of the step is a gap or a rate change that lag estimation cannot use.
    if not (dt > 0.0 and np.all(np.abs(step - dt) <= 1e-3 * dt)):
        raise ValueError("time_s must be strictly increasing and uniformly sampled")
    return float(dt)


def _pair(name: str, value: object, n: int) -> tuple[np.ndarray, np.ndarray]:
    try:
        f, w = value  # type: ignore[misc]
    except (TypeError, ValueError):
        raise ValueError(
            f"{name} must be a pair (f_hat_mps2 (N, 3), omega_hat_radps (N, 3))"
        ) from None
    out = []
    for label, arr in (("f_hat_mps2", f), ("omega_hat_radps", w)):
        arr = np.asarray(arr, dtype=float)
        if arr.shape != (n, 3):
            raise ValueError(
                f"{name} {label} must have shape ({n}, 3) like time_s, got {arr.shape}"
            )
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"{name} {label} contains non-finite values")
        out.append(arr)
    return out[0], out[1]


def _optional(value: float, defined: bool) -> float | None:
    return float(value) if defined else None


def _axis_metrics(
    time_s: np.ndarray, a: np.ndarray, s: np.ndarray, *, threshold: float, unit: str,
    dt_s: float, config: PerceptionConfig,
) -> tuple[dict[str, Any], CueEvents, CueEvents]:
    rms_a = float(np.sqrt(np.mean(a * a)))
    rms_s = float(np.sqrt(np.mean(s * s)))
    err = s - a
    floor = _NO_MOTION_FRACTION * threshold
    air_moves = float(np.std(a)) > floor
    both_move = air_moves and float(np.std(s)) > floor
    if both_move:
        lag = estimate_lag(a, s, dt_s=dt_s, max_lag_s=config.max_lag_s)
    else:
        lag = LagEstimate(lag_s=0.0, lag_samples=0, peak_correlation=0.0)
    gain = regression_gain(a, s, lag_samples=lag.lag_samples) if air_moves else 0.0
    false = events_from_mask(time_s, false_cue_mask(a, s, threshold),
                             min_duration_s=config.min_cue_duration_s)
    missing = events_from_mask(time_s, missing_cue_mask(a, s, threshold),
                               min_duration_s=config.min_cue_duration_s)
    metrics = {
        f"threshold_{unit}": float(threshold),
        f"rms_aircraft_{unit}": rms_a,
        f"rms_simulator_{unit}": rms_s,
        f"rms_error_{unit}": float(np.sqrt(np.mean(err * err))),
        "correlation": _optional(pearson(a, s), both_move),
        "peak_correlation": _optional(lag.peak_correlation, both_move),
        "gain": _optional(gain, air_moves),
        "lag_s": _optional(lag.lag_s, both_move),
        "false_cue_count": false.count,
        "false_cue_duration_s": false.total_duration_s,
        "missing_cue_count": missing.count,
        "missing_cue_duration_s": missing.total_duration_s,
        "aircraft_perceived_duration_s": float(np.count_nonzero(np.abs(a) > threshold) * dt_s),
        "simulator_perceived_duration_s": float(np.count_nonzero(np.abs(s) > threshold) * dt_s),
    }
    return metrics, false, missing


def _event_mask(events: CueEvents, n: int) -> np.ndarray:
    mask = np.zeros(n, dtype=bool)
    for start, stop in zip(events.start_index, events.stop_index, strict=True):
        mask[start:stop] = True
    return mask


def cue_fidelity_metrics(
    time_s: np.ndarray,
    *,
    aircraft: tuple[np.ndarray, np.ndarray],
    simulator: tuple[np.ndarray, np.ndarray],
    config: PerceptionConfig | None = None,
    f_hat_ref_mps2: tuple[np.ndarray, np.ndarray] | None = None,
) -> dict[str, Any]:
    """Compare simulator and aircraft perceived motion, per axis and overall.

    Parameters
    ----------
    time_s : array_like, shape (N,)
        Uniformly spaced sample times, N >= 4.
    aircraft, simulator : (ndarray (N, 3), ndarray (N, 3))
        Perceived specific force (m/s², body x, y, z) and perceived angular rate (rad/s, p, q, r)
        of each stream.
    config : PerceptionConfig, optional
        Thresholds, multiple-stimuli factor, event and lag rules; defaults to
        ``PerceptionConfig()``.
    f_hat_ref_mps2 : (array_like (3,), array_like (3,)), optional
        Perceived specific force of the trimmed state of (aircraft, simulator), subtracted
        before comparing. Default: each stream's first sample.

    Returns
    -------
    dict
        JSON-serialisable; keys as in :func:`pilsim.perception.schema.cue_fidelity_schema`.
    """
    config = PerceptionConfig() if config is None else config
    dt_s = _uniform_dt(time_s)
    t = np.asarray(time_s, dtype=float)
    n = t.size
    f_a, w_a = _pair("aircraft", aircraft, n)
    f_s, w_s = _pair("simulator", simulator, n)
    if f_hat_ref_mps2 is None:
        ref_a, ref_s = f_a[0], f_s[0]
        reference = "first_sample"
    else:
        ref_a, ref_s = (np.asarray(r, dtype=float).reshape(3) for r in f_hat_ref_mps2)
        reference = "given"
    cues_a = np.hstack([f_a - ref_a, w_a])
    cues_s = np.hstack([f_s - ref_s, w_s])
    # One contiguous series per axis: every figure below is a pass over one axis's series.
    axes_a, axes_s = np.ascontiguousarray(cues_a.T), np.ascontiguousarray(cues_s.T)
    thresholds = config.f_threshold_mps2 + config.omega_threshold_radps

    axes: dict[str, Any] = {}
    false_any = np.zeros(n, dtype=bool)
    missing_any = np.zeros(n, dtype=bool)
    false_total = missing_total = 0
    false_time = missing_time = 0.0
    for i, axis in enumerate(AXES):
        unit = "mps2" if axis in LINEAR_AXES else "radps"
        metrics, false, missing = _axis_metrics(
            t, axes_a[i], axes_s[i], threshold=thresholds[i], unit=unit, dt_s=dt_s,
            config=config,
        )
        axes[axis] = metrics
        false_any |= _event_mask(false, n)
        missing_any |= _event_mask(missing, n)
        false_total += false.count
        missing_total += missing.count
        false_time += false.total_duration_s
        missing_time += missing.total_duration_s

    # The union masks are built from events that already passed the duration rule.
    false_union = events_from_mask(t, false_any)
    missing_union = events_from_mask(t, missing_any)
    err = cues_s - cues_a
    overall = {
        "specific_force_rms_error_mps2": float(np.sqrt(np.mean(np.sum(err[:, :3] ** 2, axis=1)))),
        "angular_rate_rms_error_radps": float(np.sqrt(np.mean(np.sum(err[:, 3:] ** 2, axis=1)))),
        "false_cue_count": false_total,
        "false_cue_duration_s": false_time,
        "false_cue_any_axis_count": false_union.count,
        "false_cue_any_axis_duration_s": false_union.total_duration_s,
        "missing_cue_count": missing_total,
        "missing_cue_duration_s": missing_time,
        "missing_cue_any_axis_count": missing_union.count,
        "missing_cue_any_axis_duration_s": missing_union.total_duration_s,
    }
    return {
        "schema": SCHEMA_ID,
        "schema_version": SCHEMA_VERSION,
        "model": config.model.value,
        "otolith_gain": config.otolith_gain.value,
        "n_samples": int(n),
        "dt_s": dt_s,
        "duration_s": float(n * dt_s),
        "multiple_stimuli_factor": float(config.multiple_stimuli_factor),
        "min_cue_duration_s": float(config.min_cue_duration_s),
        "max_lag_s": float(config.max_lag_s),
        "specific_force_reference": reference,
        "axes": axes,
        "overall": overall,
    }
