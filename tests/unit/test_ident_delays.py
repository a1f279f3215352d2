"""Delays (paper §3.1.2-3.1.3): saw-tooth loop correlation and step-response dead time."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from pilsim.ident import (
    IdentificationError,
    StepPath,
    hold_to_rate,
    loop_delay,
    sample_and_hold,
    sawtooth,
    step_delay,
)

HOST_HZ = 60.0
SAMPLE_S = 1.0 / HOST_HZ


def _looped(delay_frames, n=3600, period_s=117 / 60, noise=0.0, seed=0):
    """Reference and its copy delayed by whole host frames (the host's output is held between
    frames, so what comes back is always an earlier reference sample). The default period is
    an odd number of frames, so restarts meet a 30 Hz device at both phases."""
    ref = sawtooth(n, sample_rate_hz=HOST_HZ, period_s=period_s)
    looped = np.concatenate([np.zeros(delay_frames), ref])[:n]
    rng = np.random.default_rng(seed)
    return ref, looped + noise * rng.standard_normal(n)


def test_sawtooth_ramps_and_restarts():
    x = sawtooth(240, sample_rate_hz=60.0, period_s=1.0, amplitude=2.0)
    assert x[0] == 0.0 and x[59] == pytest.approx(2.0 * 59 / 60)
    assert x[60] == 0.0 and x[120] == 0.0
    assert np.all(np.diff(x)[:59] > 0)


def test_loop_delay_of_the_paper_eight_frames():
    ref, looped = _looped(8, noise=0.01)
    est = loop_delay(ref, looped, sample_rate_hz=HOST_HZ, max_delay_s=0.5)
    assert abs(est.lag_samples - 8.0) < 0.1
    assert est.loop_delay_s == pytest.approx(0.1333, abs=SAMPLE_S)
    assert est.measurement_delay_s == pytest.approx(0.0667, abs=SAMPLE_S / 2)  # paper: 67 ms
    assert est.correlation > 0.99


@pytest.mark.parametrize("offset_s", [0.0, SAMPLE_S, 0.4 * SAMPLE_S])
@pytest.mark.parametrize("delay_frames", [5, 8, 13])
def test_loop_delay_through_a_30_hz_sample_and_hold(delay_frames, offset_s):
    # The bench samples at 30 Hz and holds: half its period (one host frame) more on average.
    ref, looped = _looped(delay_frames)
    held = sample_and_hold(looped, sample_rate_hz=HOST_HZ, hold_rate_hz=30.0, offset_s=offset_s)
    assert np.mean(held != looped) > 0.3  # the hold really changed the signal
    est = loop_delay(ref, held, sample_rate_hz=HOST_HZ, max_delay_s=0.5)
    # True delay: the mean age of the samples that come back (the bench instant's offset from
    # the host frames adds to the transport, e.g. 0.4 frame late -> 1.5 frames on average).
    n = np.arange(ref.size, dtype=float)
    age = n - sample_and_hold(n, sample_rate_hz=HOST_HZ, hold_rate_hz=30.0, offset_s=offset_s)
    mean_age = delay_frames + float(np.mean(age[60:]))
    assert mean_age == pytest.approx(delay_frames + (1.5 if 0 < offset_s < SAMPLE_S else 0.5))
    assert abs(est.lag_samples - mean_age) <= 1.0, est
    assert abs(est.loop_delay_s - mean_age * SAMPLE_S) <= SAMPLE_S


@pytest.mark.parametrize("delay_frames", [4, 8])
def test_loop_delay_of_a_record_taken_by_the_30_hz_bench(delay_frames):
    ref, looped = _looped(delay_frames)
    bench_record = looped[::2]  # what the bench itself logged at its 30 Hz instants
    est = loop_delay(ref, bench_record, sample_rate_hz=HOST_HZ, max_delay_s=0.5,
                     looped_sample_rate_hz=30.0)
    assert abs(est.lag_samples - delay_frames) <= 1.0, est
    np.testing.assert_array_equal(
        hold_to_rate(bench_record, from_rate_hz=30.0, to_rate_hz=HOST_HZ, n_samples=ref.size),
        sample_and_hold(looped, sample_rate_hz=HOST_HZ, hold_rate_hz=30.0))


def test_loop_delay_with_a_jittering_asynchronous_device():
    # Each returned sample is 8 or 9 frames old at random: the estimate is between the two.
    ref, _ = _looped(0)
    rng = np.random.default_rng(11)
    age = 8 + rng.integers(0, 2, ref.size)
    idx = np.clip(np.arange(ref.size) - age, 0, None)
    est = loop_delay(ref, ref[idx], sample_rate_hz=HOST_HZ, max_delay_s=0.5)
    assert 8.0 <= est.lag_samples <= 9.0, est


def _second_order_step(delay_s, *, fine_hz=6000.0, duration_s=3.0, step_s=1.0, noise=0.0):
    """Platform acceleration after a position step, simulated at a fine rate, sampled at 60 Hz."""
    wn, zeta = 2 * np.pi * 1.2, 0.7
    sys = (np.array([[0.0, 1.0], [-wn**2, -2 * zeta * wn]]), np.array([[0.0], [wn**2]]),
           np.array([[-wn**2, -2 * zeta * wn]]), np.array([[wn**2]]))
    t = np.arange(int(duration_s * fine_hz)) / fine_hz
    cmd_fine = (t >= step_s).astype(float)
    delayed = (t >= step_s + delay_s).astype(float)
    _, acc, _ = signal.lsim(sys, delayed, t, interp=False)
    stride = int(fine_hz / HOST_HZ)
    rng = np.random.default_rng(3)
    acc = acc[::stride] + noise * rng.standard_normal(t[::stride].size)
    return cmd_fine[::stride], acc


def test_step_delay_of_a_command_path():
    cmd, acc = _second_order_step(0.034, noise=0.05)
    est = step_delay(cmd, acc, sample_rate_hz=HOST_HZ)
    # 34 ms = 2.04 frames: first response at frame 3, crossing between frames 2 and 3.
    assert (est.step_index, est.response_index) == (60, 63)
    assert abs(est.command_delay_s - 0.034) <= SAMPLE_S / 2, est


def test_step_delay_round_trip_is_halved_as_in_the_paper():
    # Command and measurement path 34 ms each: the recorded step response shows 68 ms.
    cmd, acc = _second_order_step(0.068, noise=0.05)
    est = step_delay(cmd, acc, sample_rate_hz=HOST_HZ, path=StepPath.ROUND_TRIP)
    assert abs(est.response_delay_s - 0.068) <= SAMPLE_S / 2, est
    assert abs(est.command_delay_s - 0.034) <= SAMPLE_S / 4, est
    known = step_delay(cmd, acc, sample_rate_hz=HOST_HZ, path=StepPath.ROUND_TRIP_KNOWN_MEASUREMENT,
                       measurement_delay_s=0.034)
    assert abs(known.command_delay_s - 0.034) <= SAMPLE_S / 2, known


@pytest.mark.parametrize("delay_s", [0.0, 0.01, 0.05, 0.1, 0.1333])
def test_step_delay_is_within_half_a_frame_for_any_dead_time(delay_s):
    cmd, acc = _second_order_step(delay_s, noise=0.02)
    est = step_delay(cmd, acc, sample_rate_hz=HOST_HZ)
    assert abs(est.command_delay_s - delay_s) <= SAMPLE_S / 2 + 1e-9, est


def test_bad_delay_inputs_are_refused():
    ref, looped = _looped(6)
    with pytest.raises(IdentificationError, match="looped_sample_rate_hz"):
        loop_delay(ref, looped[::2], sample_rate_hz=HOST_HZ, max_delay_s=0.5)
    with pytest.raises(IdentificationError, match="above the target rate"):
        loop_delay(ref, looped, sample_rate_hz=HOST_HZ, max_delay_s=0.5,
                   looped_sample_rate_hz=120.0)
    with pytest.raises(IdentificationError, match="too short"):
        loop_delay(ref[:40], looped[:40], sample_rate_hz=HOST_HZ, max_delay_s=0.5)
    with pytest.raises(IdentificationError, match="constant"):
        loop_delay(ref, np.ones_like(ref), sample_rate_hz=HOST_HZ, max_delay_s=0.5)
    cmd, acc = _second_order_step(0.034)
    with pytest.raises(IdentificationError, match="no step"):
        step_delay(np.zeros_like(acc), acc, sample_rate_hz=HOST_HZ)
    with pytest.raises(IdentificationError, match="samples but response has"):
        step_delay(cmd, acc[:-1], sample_rate_hz=HOST_HZ)
    with pytest.raises(IdentificationError, match="needs measurement_delay_s"):
        step_delay(cmd, acc, sample_rate_hz=HOST_HZ, path=StepPath.ROUND_TRIP_KNOWN_MEASUREMENT)
    with pytest.raises(IdentificationError, match="no significant response"):
        step_delay(cmd, np.random.default_rng(0).standard_normal(acc.size), sample_rate_hz=HOST_HZ)
