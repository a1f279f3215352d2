r"""Parameter estimation of the platform model (paper §3.2.2, FIG 16).

Two variants fit :class:`~pilsim.ident.model.SecondOrderDelayModel` (K, f_n, ζ, τ):

* frequency domain, to a describing function, on the weighted complex error

  .. math::

      e_i = w_i \left(H(j\omega_i;\theta) - \hat H_i\right), \qquad
      w_i = \frac{v_i}{|\hat H_i| \max(r_i, 0.01)}\ \text{(RELATIVE\_NOISE, default)},\quad
      \frac{v_i}{|\hat H_i|}\ \text{(RELATIVE)},\quad v_i\ \text{(ABSOLUTE)}

  (real and imaginary parts stacked; :math:`v_i` optional user weights, :math:`r_i` the AGARD
  noise ratio of the point). The relative weight makes every frequency count alike however
  small the response is there, and for small errors it is the error in log-magnitude and phase
  (rad); the noise ratio, an estimate of that point's relative scatter, discounts points where
  the measurement is poor (e.g. accelerometers at the lowest test frequencies);

* time domain, to input/output records: the model is simulated with the same input
  (:meth:`SecondOrderDelayModel.simulate`) and :math:`e_n = w_n (y(t_n;\theta) - \hat y_n)`,
  weighted uniformly or per segment by the inverse rms of the measured output in it.

Both minimise :math:`\sum e^2` from a grid start with bounded least squares
(:mod:`pilsim.ident.fit_core`), which also gives the standard errors.
"""

from __future__ import annotations

import math
from enum import StrEnum

import numpy as np

from pilsim.ident.describing import DescribingFunction
from pilsim.ident.errors import IdentificationError
from pilsim.ident.fit_core import (
    FitDomain,
    FitResult,
    check_delay_options,
    model_from_vector,
    solve,
    standard_errors,
)
from pilsim.ident.model import InputHold, SecondOrderDelayModel
from pilsim.ident.segments import SegmentTable

__all__ = ["FrequencyWeighting", "TimeWeighting", "fit_frequency_response", "fit_time_series"]

_NOISE_FLOOR = 0.01


class FrequencyWeighting(StrEnum):
    """Weight of each frequency in :func:`fit_frequency_response`."""

    RELATIVE_NOISE = "relative_noise"
    """RELATIVE, further divided by ``max(noise_ratio, 0.01)``: a point whose output window is
    noisy (AGARD noise ratio r) has a relative DFT error of about :math:`r/\\sqrt{N}`, so it
    counts less; points cleaner than 1 % count alike. NaN noise ratios count as clean."""
    RELATIVE = "relative"
    """Complex error divided by the measured magnitude (all frequencies alike)."""
    ABSOLUTE = "absolute"
    """Plain complex error (large responses dominate)."""


class TimeWeighting(StrEnum):
    """Weight of each sample in :func:`fit_time_series`."""

    UNIFORM = "uniform"
    """All samples alike (large-amplitude segments dominate)."""
    PER_SEGMENT = "per_segment"
    """Samples of each segment divided by the rms of the measured output there; needs a table."""


def fit_frequency_response(
    df: DescribingFunction,
    *,
    weighting: FrequencyWeighting = FrequencyWeighting.RELATIVE_NOISE,
    weights: np.ndarray | None = None,
    initial: SecondOrderDelayModel | None = None,
    fixed_delay_s: float | None = None,
    max_delay_s: float = 0.5,
    hold: InputHold | None = None,
    sample_rate_hz: float | None = None,
) -> FitResult:
    r"""Fit the delay + second-order model to a describing function (frequency domain).

    Parameters
    ----------
    df : DescribingFunction
        Measured H, e.g. platform position → position (see ``as_*_kind`` options of
        :func:`~pilsim.ident.describing.describing_functions`).
    weighting : FrequencyWeighting, optional
    weights : ndarray, optional
        Extra non-negative weight per frequency (e.g. to drop a noisy point with 0).
    initial : SecondOrderDelayModel, optional
        Start point; default: the best point of a grid.
    fixed_delay_s : float, optional
        Hold the delay at this value (e.g. a measured τ1) and fit K, f_n, ζ only.
    max_delay_s : float, optional
        Upper bound of the delay (default 0.5 s).
    hold : InputHold, optional
        Default None: the continuous :math:`H(j\omega)` is fitted (the system saw a sinusoid).
        If the input samples were held by the host (``ZERO_ORDER``) the measured H contains the
        hold (about half a sample of delay); give the hold and ``sample_rate_hz`` to fit the
        sampled response :meth:`SecondOrderDelayModel.sampled_frequency_response` instead, so
        the delay means the same as in :func:`fit_time_series`.
    sample_rate_hz : float, optional
        Rate of the held input; required with ``hold``.
    """
    check_delay_options(fixed_delay_s, max_delay_s)
    if (hold is None) != (sample_rate_hz is None):
        raise IdentificationError("hold and sample_rate_hz go together: give both or neither")

    def response(model: SecondOrderDelayModel, freq: np.ndarray) -> np.ndarray:
        if hold is None:
            return model.frequency_response(freq)
        return model.sampled_frequency_response(freq, sample_rate_hz=sample_rate_hz, hold=hold)

    f = df.frequency_hz
    h = df.response
    if f.size * 2 < (4 if fixed_delay_s is None else 3):
        raise IdentificationError(f"{f.size} frequencies are too few to fit the model")
    v = np.ones(f.shape) if weights is None else np.asarray(weights, dtype=float).ravel()
    if v.shape != f.shape or np.any(v < 0.0) or not np.all(np.isfinite(v)):
        raise IdentificationError(f"weights must be {f.size} finite non-negative values")
    if weighting in (FrequencyWeighting.RELATIVE, FrequencyWeighting.RELATIVE_NOISE):
        if np.any(np.abs(h) == 0.0):
            raise IdentificationError("relative weighting needs a non-zero measured response")
        w = v / np.abs(h)
        if weighting is FrequencyWeighting.RELATIVE_NOISE:
            w = w / np.maximum(np.nan_to_num(df.noise_ratio, nan=0.0), _NOISE_FLOOR)
    elif weighting is FrequencyWeighting.ABSOLUTE:
        w = v
    else:
        raise IdentificationError(f"unknown frequency weighting {weighting!r}")

    def stack(z: np.ndarray) -> np.ndarray:
        return np.concatenate([z.real, z.imag])

    data = stack(w * h)
    if not np.any(data != 0.0):
        raise IdentificationError("all weights are zero: nothing to fit")

    def unit_gain(fn: float, zeta: float, tau: float) -> tuple[np.ndarray, np.ndarray]:
        g = response(SecondOrderDelayModel(natural_frequency_hz=fn, damping=zeta, delay_s=tau), f)
        return stack(w * g), data

    def residual(theta: np.ndarray) -> np.ndarray:
        return stack(w * response(model_from_vector(theta, fixed_delay_s), f)) - data

    f_grid = np.geomspace(f.min() / 2.0, f.max() * 2.0, 24)
    sol = solve(unit_gain, residual, initial=initial, fixed_delay_s=fixed_delay_s,
                f_grid_hz=f_grid, max_delay_s=max_delay_s)
    norm = math.sqrt(float(np.sum(sol.fun**2)) / float(np.sum(data**2)))
    return FitResult(
        model=model_from_vector(sol.x, fixed_delay_s),
        standard_error=standard_errors(sol.jac, sol.fun, fixed_delay_s is not None),
        normalised_residual=norm, variance_accounted_for=1.0 - norm**2, n_points=int(f.size),
        domain=FitDomain.FREQUENCY, success=bool(sol.success), message=str(sol.message),
    )


def _sample_weights(
    y: np.ndarray, weighting: TimeWeighting, table: SegmentTable | None, sample_rate_hz: float
) -> np.ndarray:
    if table is not None:
        if not math.isclose(table.sample_rate_hz, sample_rate_hz, rel_tol=1e-9):
            raise IdentificationError(
                f"the records are sampled at {sample_rate_hz:g} Hz but the segment table is for "
                f"{table.sample_rate_hz:g} Hz")
        if y.size < table.n_samples:
            raise IdentificationError(
                f"the records have {y.size} samples, shorter than the test ({table.n_samples})")
    if weighting is TimeWeighting.UNIFORM:
        return np.ones(y.size)
    if weighting is TimeWeighting.PER_SEGMENT:
        if table is None:
            raise IdentificationError("TimeWeighting.PER_SEGMENT needs the segment table")
        w = np.zeros(y.size)
        for seg in table.segments:
            part = y[seg.start_index:seg.stop_index]
            rms = float(np.sqrt(np.mean((part - part.mean()) ** 2)))
            if rms > 0.0:
                w[seg.start_index:seg.stop_index] = 1.0 / rms
        return w
    raise IdentificationError(f"unknown time weighting {weighting!r}")


def fit_time_series(
    input_signal: np.ndarray,
    output_signal: np.ndarray,
    *,
    sample_rate_hz: float,
    hold: InputHold = InputHold.ZERO_ORDER,
    weighting: TimeWeighting = TimeWeighting.UNIFORM,
    table: SegmentTable | None = None,
    initial: SecondOrderDelayModel | None = None,
    fixed_delay_s: float | None = None,
    max_delay_s: float = 0.5,
) -> FitResult:
    """Fit the delay + second-order model to input/output records (time domain).

    Parameters
    ----------
    input_signal, output_signal : ndarray, shape (n,)
        Same kind (e.g. position command and measured position), same rate; the system is
        assumed at rest in the steady state of ``input_signal[0]`` before the record.
    sample_rate_hz : float
    hold : InputHold, optional
        How the model sees the input between samples (default zero-order hold, the host's
        command).
    weighting : TimeWeighting, optional
    table : SegmentTable, optional
        Segments of the excitation (for :attr:`TimeWeighting.PER_SEGMENT` and length checks).
    initial, fixed_delay_s, max_delay_s
        As in :func:`fit_frequency_response`.
    """
    check_delay_options(fixed_delay_s, max_delay_s)
    u = np.asarray(input_signal, dtype=float)
    y = np.asarray(output_signal, dtype=float)
    if u.ndim != 1 or u.shape != y.shape:
        raise IdentificationError(
            f"input and output must be 1-D of equal length, got {u.shape}, {y.shape}")
    if not (np.all(np.isfinite(u)) and np.all(np.isfinite(y))):
        raise IdentificationError("input and output must be finite")
    if u.size < 8:
        raise IdentificationError(f"{u.size} samples are too few to fit the model")
    w = _sample_weights(y, weighting, table, sample_rate_hz)
    data = w * y
    if not np.any(data != 0.0):
        raise IdentificationError("the weighted output is zero everywhere: nothing to fit")

    def unit_gain(fn: float, zeta: float, tau: float) -> tuple[np.ndarray, np.ndarray]:
        m = SecondOrderDelayModel(natural_frequency_hz=fn, damping=zeta, delay_s=tau)
        return w * m.simulate(u, sample_rate_hz=sample_rate_hz, hold=hold), data

    def residual(theta: np.ndarray) -> np.ndarray:
        model = model_from_vector(theta, fixed_delay_s)
        return w * model.simulate(u, sample_rate_hz=sample_rate_hz, hold=hold) - data

    f_grid = np.geomspace(0.05, 0.4 * sample_rate_hz, 24)
    sol = solve(unit_gain, residual, initial=initial, fixed_delay_s=fixed_delay_s,
                f_grid_hz=f_grid, max_delay_s=max_delay_s)
    model = model_from_vector(sol.x, fixed_delay_s)
    y_fit = model.simulate(u, sample_rate_hz=sample_rate_hz, hold=hold)
    used = w > 0.0
    vaf = 1.0 - float(np.var(y[used] - y_fit[used])) / float(np.var(y[used]))
    norm = math.sqrt(float(np.sum(sol.fun**2)) / float(np.sum(data**2)))
    return FitResult(
        model=model, standard_error=standard_errors(sol.jac, sol.fun, fixed_delay_s is not None),
        normalised_residual=norm, variance_accounted_for=vaf, n_points=int(np.count_nonzero(used)),
        domain=FitDomain.TIME, success=bool(sol.success), message=str(sol.message),
    )
