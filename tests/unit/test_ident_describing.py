"""Describing functions (paper Eq. 7-10) against exactly known linear and non-linear responses."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import signal

from pilsim.ident import (
    AgardPlan,
    DescribingFunction,
    IdentificationError,
    SignalKind,
    describing_functions,
    fundamental_amplitude,
    generate_excitation,
    identify,
    noise_ratio,
    platform_from_cascade,
    remove_delay,
)

FN_HZ, ZETA, DELAY_S = 1.5, 0.6, 0.05
ACC, POS = SignalKind.ACCELERATION, SignalKind.POSITION


def _second_order(fn_hz=FN_HZ, zeta=ZETA):
    wn = 2 * np.pi * fn_hz
    return wn, np.array([[0.0, 1.0], [-wn**2, -2 * zeta * wn]]), np.array([[0.0], [wn**2]])


def _assert_matches(df, h_true, rel=5e-3, deg=0.5):
    err_mag = np.abs(df.magnitude / np.abs(h_true) - 1.0)
    err_deg = np.abs(np.degrees(np.angle(df.response / h_true)))
    assert err_mag.max() < rel, f"magnitude errors {err_mag}"
    assert err_deg.max() < deg, f"phase errors (deg) {err_deg}"
    return err_mag.max(), err_deg.max()


def test_discrete_system_matches_dfreqresp_exactly():
    rate = 120.0
    ex = generate_excitation(AgardPlan(), 0.1, sample_rate_hz=rate)
    _, a, b = _second_order()
    ad, bd, cd, dd, _ = signal.cont2discrete((a, b, np.array([[1.0, 0.0]]), np.zeros((1, 1))),
                                             1 / rate, method="zoh")
    num, den = signal.ss2tf(ad, bd, cd, dd)
    num = num[0]
    delay_n = 6  # 50 ms

    def system(x):
        return signal.lfilter(num, den, np.concatenate([np.zeros(delay_n), x])[: x.size])

    u = ex.value
    df = identify(system, ex)
    np.testing.assert_array_equal(
        df.response, describing_functions(u, system(u), ex.table, sample_rate_hz=rate).response)
    w = 2 * np.pi * df.frequency_hz / rate
    # dfreqresp reads polynomials in z; the leading zero of ss2tf's numerator is redundant there.
    _, h = signal.dfreqresp((np.trim_zeros(num, "f"), den, 1 / rate), w=w)
    h_true = h * np.exp(-1j * w * delay_n)
    mag_err, deg_err = _assert_matches(df, h_true)
    assert mag_err < 1e-4 and deg_err < 1e-2  # exact up to the decayed transient
    assert df.noise_ratio.max() < 1e-3


@pytest.fixture(scope="module")
def continuous_test():
    """Second order + 50 ms delay, simulated at 1200 Hz; platform acceleration is measured."""
    rate = 1200.0
    ex = generate_excitation(AgardPlan(), 0.05, sample_rate_hz=rate)
    wn, a, b = _second_order()
    c_acc = np.array([[-wn**2, -2 * ZETA * wn]])
    d_acc = np.array([[wn**2]])
    delay_n = int(round(DELAY_S * rate))
    u_delayed = np.concatenate([np.zeros(delay_n), ex.value])[: ex.value.size]
    _, acc, _ = signal.lsim((a, b, c_acc, d_acc), u_delayed, ex.time_s)
    return ex, acc


def _analytic(f_hz, delay_s=DELAY_S):
    s = 2j * np.pi * f_hz
    wn = 2 * np.pi * FN_HZ
    return wn**2 / (s**2 + 2 * ZETA * wn * s + wn**2) * np.exp(-s * delay_s)


@pytest.mark.slow
def test_continuous_system_at_1200_hz_and_decimated_to_120_hz(continuous_test):
    ex, acc = continuous_test
    df = describing_functions(ex.value, acc, ex.table, sample_rate_hz=1200.0,
                              output_kind=ACC, as_output_kind=POS)
    _assert_matches(df, _analytic(df.frequency_hz))
    assert df.noise_ratio.max() < 1e-3
    # The same records seen by a 120 Hz loop.
    ex120 = generate_excitation(AgardPlan(), 0.05, sample_rate_hz=120.0)
    np.testing.assert_allclose(ex.value[::10], ex120.value, atol=1e-12)
    df120 = describing_functions(ex.value[::10], acc[::10], ex120.table, sample_rate_hz=120.0,
                                 output_kind=ACC, as_output_kind=POS)
    _assert_matches(df120, _analytic(df120.frequency_hz))


@pytest.mark.slow
def test_input_kind_conversion_and_command_delay_removal(continuous_test):
    ex, acc = continuous_test
    # Treat the command as an acceleration command (derive it from the position: -w^2 x), and
    # remove the known 50 ms command delay (Eq. 9): acceleration -> acceleration, no delay.
    w_seg = 2 * np.pi * ex.table.frequencies_hz
    acc_cmd = np.zeros_like(ex.value)
    for seg, w in zip(ex.table.segments, w_seg, strict=True):
        sl = slice(seg.start_index, seg.stop_index)
        acc_cmd[sl] = -w**2 * ex.value[sl]
    df = describing_functions(acc_cmd, acc, ex.table, sample_rate_hz=1200.0,
                              input_kind=ACC, output_kind=ACC,
                              command_delay_s=DELAY_S)
    _assert_matches(df, _analytic(df.frequency_hz, delay_s=0.0))
    df_pos = describing_functions(ex.value, acc, ex.table, sample_rate_hz=1200.0,
                                  output_kind=ACC, as_output_kind=POS)
    _assert_matches(remove_delay(df_pos, DELAY_S), _analytic(df.frequency_hz, delay_s=0.0))


def test_phase_is_unwrapped_along_frequency():
    rate = 60.0
    ex = generate_excitation(AgardPlan(), 1.0, sample_rate_hz=rate)
    delay_n = 12  # 0.2 s: -422 deg at 5.86 Hz
    y = np.concatenate([np.zeros(delay_n), ex.value])[: ex.value.size]
    df = describing_functions(ex.value, y, ex.table, sample_rate_hz=rate)
    np.testing.assert_allclose(df.phase_deg, -360.0 * df.frequency_hz * 0.2, atol=1e-6)
    np.testing.assert_allclose(df.magnitude_db, 0.0, atol=1e-9)


def test_noise_ratio_of_a_known_third_harmonic_and_of_white_noise():
    rate = 60.0
    ex = generate_excitation(AgardPlan(), 2.0, sample_rate_hz=rate)
    y = ex.value.copy()
    for seg in ex.table.segments:
        t = np.arange(seg.stop_index - seg.start_index) / rate
        third = 0.1 * 2.0 * np.sin(3 * 2 * np.pi * seg.frequency_hz * t + 0.7)
        y[seg.start_index:seg.stop_index] += third
    df = describing_functions(ex.value, y + 5.0, ex.table, sample_rate_hz=rate)  # offset ignored
    np.testing.assert_allclose(df.noise_ratio, 0.1, rtol=0.01)
    np.testing.assert_allclose(df.magnitude, 1.0, rtol=1e-9)
    assert df.input_noise_ratio.max() < 1e-9
    rng = np.random.default_rng(7)
    noisy = ex.value + 0.1 * rng.standard_normal(ex.value.size)
    df_noise = describing_functions(ex.value, noisy, ex.table, sample_rate_hz=rate)
    # sigma / rms(fundamental) = 0.1 / (2 / sqrt 2)
    np.testing.assert_allclose(df_noise.noise_ratio, 0.1 / np.sqrt(2.0), rtol=0.1)


@settings(max_examples=60, deadline=None)
@given(k=st.integers(1, 200), amp=st.floats(1e-3, 1e3), phase=st.floats(-3.1, 3.1),
       offset=st.floats(-10.0, 10.0))
def test_fundamental_of_any_whole_period_window_is_its_complex_amplitude(k, amp, phase, offset):
    n = np.arange(1024)
    x = offset + amp * np.cos(2 * np.pi * k * n / 1024 + phase)
    c = fundamental_amplitude(x, k)
    assert abs(c - amp * np.exp(1j * phase)) <= 1e-9 * (amp + abs(offset))
    assert noise_ratio(x, k) <= 1e-9 * (1.0 + abs(offset) / amp)


def test_cubic_nonlinearity_has_its_classical_describing_function():
    # y = u - c u^3 with u = A sin: fundamental (A - 3cA^3/4), third harmonic -cA^3/4.
    rate, amp, c = 60.0, 1.0, 0.2
    ex = generate_excitation(AgardPlan(), amp, sample_rate_hz=rate)
    df = identify(lambda u: u - c * u**3, ex)
    np.testing.assert_allclose(df.response, 1.0 - 0.75 * c * amp**2, rtol=1e-9)
    expected = (c * amp**3 / 4) / (amp - 0.75 * c * amp**3)
    np.testing.assert_allclose(df.noise_ratio, expected, rtol=1e-6)
    assert noise_ratio(np.sin(2 * np.pi * 3 * np.arange(64) / 64), 3) < 1e-12


def test_platform_from_cascade_recovers_the_platform_part():
    # H_ca: a 2nd-order washout s^2/(s^2 + 2*0.7*1.5 s + 1.5^2) (Tustin); H_p: ZOH second order
    # with a 4-sample delay; both discrete at 120 Hz so their responses are known exactly.
    rate = 120.0
    plan = AgardPlan(hold_s=30.0)  # the washout's slow pole needs ~13 s to settle
    ex = generate_excitation(plan, 1.0, sample_rate_hz=rate)
    b_ca, a_ca = signal.bilinear([1.0, 0.0, 0.0], [1.0, 2.1, 2.25], fs=rate)
    _, a, b = _second_order(fn_hz=0.9, zeta=0.3)
    ad, bd, cd, dd, _ = signal.cont2discrete((a, b, np.array([[1.0, 0.0]]), np.zeros((1, 1))),
                                             1 / rate, method="zoh")
    num_p, den_p = signal.ss2tf(ad, bd, cd, dd)
    num_p = np.trim_zeros(num_p[0], "f")  # leading zero of the strictly proper ZOH model
    delay_n = 4

    def cueing(u):
        return signal.lfilter(b_ca, a_ca, u)

    def cueing_and_platform(u):
        x = np.concatenate([np.zeros(delay_n), cueing(u)])[: u.size]
        return signal.lfilter(np.concatenate([[0.0], num_p]), den_p, x)

    h_ca = identify(cueing, ex)
    h_total = identify(cueing_and_platform, ex)
    h_p = platform_from_cascade(h_total, h_ca)
    w = 2 * np.pi * h_p.frequency_hz / rate
    _, h_true = signal.dfreqresp((num_p, den_p, 1 / rate), w=w)
    h_true = h_true * np.exp(-1j * w * delay_n)
    _assert_matches(h_p, h_true)
    # Also with H_ca as the analytic array of the cueing filter.
    _, h_ca_exact = signal.freqz(b_ca, a_ca, worN=w)
    _assert_matches(platform_from_cascade(h_total, h_ca_exact), h_true)


def test_bad_records_are_refused():
    ex = generate_excitation(AgardPlan(), 1.0, sample_rate_hz=60.0)
    u = ex.value
    with pytest.raises(IdentificationError, match="120 Hz but the excitation table is for 60 Hz"):
        describing_functions(u, u, ex.table, sample_rate_hz=120.0)
    with pytest.raises(IdentificationError, match="shorter than the test"):
        describing_functions(u[:5000], u[:5000], ex.table, sample_rate_hz=60.0)
    with pytest.raises(IdentificationError, match="samples but output has"):
        describing_functions(u, np.concatenate([u, u[:3]]), ex.table, sample_rate_hz=60.0)
    silent = u.copy()
    silent[ex.table.segments[3].window] = 0.0
    with pytest.raises(IdentificationError, match="no component at 0.46875 Hz"):
        describing_functions(silent, u, ex.table, sample_rate_hz=60.0)
    with pytest.raises(IdentificationError, match="returned shape"):
        identify(lambda x: x[:-1], ex)
    other = DescribingFunction.from_response([1.0, 2.0], [1.0, 1.0])
    with pytest.raises(IdentificationError, match="different frequencies"):
        platform_from_cascade(identify(lambda x: x, ex), other)
