"""Command delay τ1 and servo dynamics: step delay and the platform describing function."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pilsim.platform import HexapodPlatform, delay_frames
from pilsim.platform.dynamics import DelayLine, ServoMode, ServoParams
from pilsim.scenario.platform import DynamicsConfig, PlatformConfig

DT = 1.0 / 120.0


def test_delay_rounding_to_whole_frames() -> None:
    assert delay_frames(0.034, 1 / 120) == 4  # 4.08 frames
    assert delay_frames(0.034, 1 / 60) == 2  # 2.04
    assert delay_frames(0.025, 0.01) == 3  # 2.5 rounds half up
    assert delay_frames(0.0, DT) == 0
    line = DelayLine(2, np.zeros(1))
    out = [float(line.push(np.array([v]))[0]) for v in (1.0, 2.0, 3.0, 4.0)]
    assert out == [0.0, 0.0, 1.0, 2.0]


@pytest.mark.parametrize("delay_ms", [34.0, 100.0])
def test_step_command_shows_the_configured_delay_within_one_frame(delay_ms: float) -> None:
    cfg = PlatformConfig(dynamics=DynamicsConfig(command_delay_ms=delay_ms))
    plat = HexapodPlatform(cfg, dt_s=DT, seed=0)
    n, k0 = 240, 30
    cmd = np.zeros((n, 6))
    cmd[k0:, 2] = -0.05  # 5 cm heave step (up)
    trace = plat.run(cmd)
    moved = np.flatnonzero(np.abs(trace.pose[:, 2]) > 1e-12)[0]
    t_first_motion = trace.time_s[moved]
    measured_delay_s = t_first_motion - k0 * DT  # the command applies at the start of frame k0
    # The servo needs one frame to show any motion, so the first motion is one frame after τ1.
    assert abs(measured_delay_s - DT - delay_ms * 1e-3) <= DT
    # The delayed command is exactly the command n frames earlier.
    nd = plat.params.command_delay_frames
    assert np.array_equal(trace.pose_cmd[nd:, 2], cmd[:-nd, 2])


def _describing_function(plat: HexapodPlatform, axis: int, freq_hz: float) -> complex:
    """H = X_out(f)/X_in(f) at the excitation frequency (paper Eq. 7), 10 % of the limits."""
    lim = plat.params.limits
    w = 2 * math.pi * freq_hz
    amp = 0.1 * min(lim.excursion[axis], lim.velocity[axis] / w, lim.acceleration[axis] / w**2)
    n_settle = int(3.0 / DT)  # servo transient e^{-ζω_n t} < 0.2 % after 3 s
    n_cycles = max(3, round(3 * freq_hz))
    n = n_settle + round(n_cycles / freq_hz / DT)
    t_cmd = np.arange(n) * DT
    cmd = np.zeros((n, 6))
    cmd[:, axis] = amp * np.sin(w * t_cmd)
    trace = plat.run(cmd)
    assert not trace.interventions.any(), trace.intervention_totals()
    s = slice(n_settle, n)
    out = np.sum(trace.pose[s, axis] * np.exp(-1j * w * trace.time_s[s]))
    inp = np.sum(cmd[s, axis] * np.exp(-1j * w * t_cmd[s]))
    return complex(out / inp)


@pytest.mark.parametrize("axis", [0, 3])  # surge and roll
def test_describing_function_resonance_and_delay_phase(axis: int) -> None:
    plat = HexapodPlatform(PlatformConfig(), dt_s=DT, seed=0)
    servo = plat.params.servo
    w_peak, mag_peak = servo.resonance()
    f_peak = w_peak[axis] / (2 * math.pi)
    assert abs(f_peak - 0.869) < 0.002  # ω_n = 2π·1 Hz, ζ = 0.35: near paper FIG 11's 0.9 Hz
    freqs = np.linspace(0.6, 1.2, 13)
    h = np.array([_describing_function(plat, axis, f) for f in freqs])
    mag = np.abs(h)
    i = int(np.argmax(mag))
    # Parabolic interpolation of the peak through the three samples around the maximum.
    y0, y1, y2 = mag[i - 1], mag[i], mag[i + 1]
    offset = 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2)
    f_meas = freqs[i] + offset * (freqs[1] - freqs[0])
    assert abs(f_meas - f_peak) < 0.02 * f_peak
    assert abs(y1 - mag_peak[axis]) < 0.01 * mag_peak[axis]
    # Phase beyond the analytic servo phase is the delay: τ1 frames plus the half-frame hold.
    analytic = servo.frequency_response(2 * math.pi * freqs)[:, axis]
    extra_lag_s = -np.angle(h / analytic) / (2 * math.pi * freqs)
    expected_s = plat.params.command_delay_frames * DT + DT / 2
    assert np.max(np.abs(extra_lag_s - expected_s)) < 0.5e-3
    # And the delay is the configured τ1 = 34 ms within one frame.
    assert abs(np.mean(extra_lag_s) - DT / 2 - 0.034) < DT


def test_discrete_gains_tend_to_continuous_ones() -> None:
    servo = ServoParams(ServoMode.DOF, np.full(6, 2 * math.pi), np.full(6, 0.35))
    k_e, k_v = servo.discrete_gains(1e-5)
    assert np.max(np.abs(k_e / servo.stiffness - 1)) < 1e-4
    assert np.max(np.abs(k_v / servo.damping - 1)) < 1e-4
    over = ServoParams(ServoMode.DOF, np.full(6, 2 * math.pi), np.full(6, 1.5))
    assert np.all(np.isfinite(over.discrete_gains(DT)[0]))


def test_actuator_servo_mode_tracks_small_commands() -> None:
    cfg = PlatformConfig.model_validate_json('{"dynamics": {"servo_mode": "actuator"}}')
    plat = HexapodPlatform(cfg, dt_s=DT, seed=0)
    n = 600
    cmd = np.tile([0.05, -0.03, 0.02, 0.02, -0.01, 0.03], (n, 1))
    trace = plat.run(cmd)
    assert np.max(np.abs(trace.pose[-1] - cmd[-1])) < 1e-4
    assert not trace.interventions.any()
