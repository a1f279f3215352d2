"""Scripted excitation signals as functions of time (flight-test inputs).

Each function maps a configuration and a time to a normalised control deflection; they are pure,
so the same time always gives the same value.
"""

from __future__ import annotations

import math

from pilsim.scenario.pilot import (
    DoubletSignal,
    SineSweepSignal,
    Signal3211,
    StepSignal,
    SumOfSinesSignal,
)

# Multistep sign pattern and widths in time units: 3-2-1-1.
_PATTERN_3211 = ((3.0, 1.0), (2.0, -1.0), (1.0, 1.0), (1.0, -1.0))


def step_value(signal: StepSignal, time_s: float) -> float:
    """Value of a step held for ``hold_s`` (or to the end)."""
    tau = time_s - signal.start_s
    if tau < 0.0 or (signal.hold_s is not None and tau >= signal.hold_s):
        return 0.0
    return signal.amplitude


def doublet_value(signal: DoubletSignal, time_s: float) -> float:
    """Value of a doublet: +A for one pulse width, then -A for one pulse width."""
    tau = time_s - signal.start_s
    if tau < 0.0 or tau >= 2.0 * signal.pulse_s:
        return 0.0
    return signal.amplitude if tau < signal.pulse_s else -signal.amplitude


def multistep_3211_value(signal: Signal3211, time_s: float) -> float:
    """Value of a 3-2-1-1 multistep."""
    tau = (time_s - signal.start_s) / signal.pulse_s
    if tau < 0.0:
        return 0.0
    edge = 0.0
    for width, sign in _PATTERN_3211:
        edge += width
        if tau < edge:
            return sign * signal.amplitude
    return 0.0


def sine_sweep_value(signal: SineSweepSignal, time_s: float) -> float:
    r"""Value of a linear chirp.

    .. math:: u(\tau) = A \sin\left(2\pi\left(f_0\tau + \frac{f_1 - f_0}{2T}\tau^2\right)\right),
              \quad 0 \le \tau < T
    """
    tau = time_s - signal.start_s
    if tau < 0.0 or tau >= signal.sweep_s:
        return 0.0
    rate = (signal.f_end_hz - signal.f_start_hz) / signal.sweep_s
    phase = 2.0 * math.pi * (signal.f_start_hz * tau + 0.5 * rate * tau * tau)
    return signal.amplitude * math.sin(phase)


def sum_of_sines_value(signal: SumOfSinesSignal, time_s: float) -> float:
    """Value of a sum of sines, each ``A_k sin(2 pi f_k tau + phi_k)``."""
    tau = time_s - signal.start_s
    if tau < 0.0 or (signal.length_s is not None and tau >= signal.length_s):
        return 0.0
    phases = signal.phases_deg or (0.0,) * len(signal.frequencies_hz)
    return sum(
        a * math.sin(2.0 * math.pi * f * tau + math.radians(p))
        for f, a, p in zip(signal.frequencies_hz, signal.amplitudes, phases)
    )


SIGNAL_FUNCTIONS = {
    "step": step_value,
    "doublet": doublet_value,
    "3211": multistep_3211_value,
    "sine_sweep": sine_sweep_value,
    "sum_of_sines": sum_of_sines_value,
}
