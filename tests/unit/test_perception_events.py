"""False-cue, missing-cue and exceedance detection on signals built for a known answer."""

import numpy as np
import pytest

from pilsim.perception import (
    detect_exceedances,
    detect_false_cues,
    detect_missing_cues,
    events_from_mask,
)

DT_S = 0.01
N = 1000
THRESHOLD = 0.1


def _grid():
    return np.arange(N) * DT_S


def _pulses(spans, value):
    x = np.zeros(N)
    for start, stop in spans:
        x[start:stop] = value
    return x


def test_simulator_cue_without_aircraft_cue_is_a_false_cue():
    sim = _pulses([(50, 60), (200, 225), (400, 407)], 2.0 * THRESHOLD)
    sim[600:650] = 0.5 * THRESHOLD  # below threshold: not perceived, not a false cue
    events = detect_false_cues(_grid(), np.zeros(N), sim, THRESHOLD)
    assert events.count == 3
    assert events.total_duration_s == pytest.approx((10 + 25 + 7) * DT_S, abs=1e-12)
    assert list(events.start_index) == [50, 200, 400]
    assert list(events.stop_index) == [60, 225, 407]
    assert events.start_time_s[1] == pytest.approx(2.0, abs=1e-12)


def test_opposite_sign_above_threshold_is_false_not_missing():
    aircraft = _pulses([(100, 150)], 2.0 * THRESHOLD)
    sim = _pulses([(120, 130)], -2.0 * THRESHOLD)
    false = detect_false_cues(_grid(), aircraft, sim, THRESHOLD)
    missing = detect_missing_cues(_grid(), aircraft, sim, THRESHOLD)
    assert (false.count, false.total_duration_s) == (1, pytest.approx(10 * DT_S, abs=1e-12))
    assert missing.count == 2
    assert list(missing.duration_s) == pytest.approx([20 * DT_S, 20 * DT_S], abs=1e-12)


def test_same_sign_cues_are_neither_false_nor_missing():
    aircraft = _pulses([(100, 150)], 3.0 * THRESHOLD)
    sim = _pulses([(100, 150)], 1.5 * THRESHOLD)
    assert detect_false_cues(_grid(), aircraft, sim, THRESHOLD).count == 0
    assert detect_missing_cues(_grid(), aircraft, sim, THRESHOLD).count == 0


def test_missing_cue_counts_the_aircraft_cue_the_simulator_drops():
    aircraft = _pulses([(10, 40), (500, 800)], -5.0 * THRESHOLD)
    sim = _pulses([(600, 700)], -5.0 * THRESHOLD)
    events = detect_missing_cues(_grid(), aircraft, sim, THRESHOLD)
    assert events.count == 3  # 10-40, 500-600, 700-800
    assert events.total_duration_s == pytest.approx((30 + 100 + 100) * DT_S, abs=1e-12)


def test_values_at_the_threshold_are_not_perceived():
    sim = _pulses([(0, 100)], THRESHOLD)
    assert detect_false_cues(_grid(), np.zeros(N), sim, THRESHOLD).count == 0


def test_minimum_duration_drops_short_events_only():
    sim = _pulses([(50, 60), (200, 225), (400, 407)], 2.0 * THRESHOLD)
    events = detect_false_cues(_grid(), np.zeros(N), sim, THRESHOLD, min_duration_s=10 * DT_S)
    assert events.count == 2  # the 10-sample event stays, the 7-sample one goes
    assert events.total_duration_s == pytest.approx(35 * DT_S, abs=1e-12)


def test_events_touching_the_ends_of_the_record():
    x = _pulses([(0, 5), (990, 1000)], 1.0)
    events = events_from_mask(_grid(), x > 0.5)
    assert events.count == 2
    assert list(events.duration_s) == pytest.approx([5 * DT_S, 10 * DT_S], abs=1e-12)
    assert events.summary() == {"count": 2, "duration_s": pytest.approx(15 * DT_S, abs=1e-12)}


def test_exceedance_of_a_rate_threshold():
    # Tilt rate as a triangle 0 -> 6 -> 0 deg/s over 2 s: above 3 deg/s for the middle second.
    t = _grid()
    rate_degps = np.interp(t, [0.0, 1.0, 2.0, 10.0], [0.0, 6.0, 0.0, 0.0])
    events = detect_exceedances(t, np.radians(rate_degps), np.radians(3.0))
    assert events.count == 1
    assert events.total_duration_s == pytest.approx(1.0, abs=1.001 * DT_S)  # one sample
    assert events.start_time_s[0] == pytest.approx(0.5, abs=1.001 * DT_S)


def test_non_uniform_time_weights_each_sample_by_its_interval():
    t = np.array([0.0, 0.1, 0.3, 0.6, 1.0])
    events = events_from_mask(t, np.array([False, True, True, False, True]))
    assert list(events.duration_s) == pytest.approx([0.2 + 0.3, 0.4], abs=1e-12)


def test_bad_input_is_rejected():
    with pytest.raises(ValueError, match="strictly increasing"):
        detect_exceedances(np.array([0.0, 0.0, 1.0]), np.zeros(3), 1.0)
    with pytest.raises(ValueError, match="threshold"):
        detect_exceedances(_grid(), np.zeros(N), -1.0)
    with pytest.raises(ValueError, match=r"simulator must have shape \(1000,\)"):
        detect_false_cues(_grid(), np.zeros(N), np.zeros(N - 1), 1.0)
