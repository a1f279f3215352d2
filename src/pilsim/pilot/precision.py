"""One loop of the synthetic pilot: McRuer's precision model, discretised, with delay and remnant."""

from __future__ import annotations

from collections import deque

import numpy as np
from scipy import signal

from pilsim.scenario.pilot import ChannelConfig


def precision_model_tf(config: ChannelConfig) -> tuple[np.ndarray, np.ndarray]:
    r"""Numerator and denominator (in s) of the delay-free part of the precision model.

    .. math::
        \frac{K_p (T_L s + 1)}{(T_I s + 1)(T_N s + 1)(s^2/\omega_N^2 + 2\zeta_N s/\omega_N + 1)}

    Parameters
    ----------
    config : ChannelConfig

    Returns
    -------
    num, den : ndarray
        Polynomial coefficients, highest power first.
    """
    wn = config.neuromuscular_frequency_radps
    num = config.gain * (np.array([config.lead_s, 1.0]) if config.lead_s > 0.0 else np.array([1.0]))
    den = np.polymul([config.lag_s, 1.0], [config.neuromuscular_lag_s, 1.0])
    den = np.polymul(den, [1.0 / wn**2, 2.0 * config.neuromuscular_damping / wn, 1.0])
    return num, den


class PrecisionPilotChannel:
    """Stepped precision-model channel: delay line, then the discretised transfer function.

    The delay acts on the input (what the pilot sees is late); the linear part is discretised by
    zero-order hold, exact for inputs held over a frame. The remnant is white Gaussian noise
    through a first-order low-pass, scaled to ``remnant_std``, added to the output.

    Parameters
    ----------
    config : ChannelConfig
    dt_s : float
        Frame period.
    rng : numpy.random.Generator
        Source of the remnant (seeded by the caller).
    """

    def __init__(self, config: ChannelConfig, dt_s: float, rng: np.random.Generator) -> None:
        self.config = config
        num, den = precision_model_tf(config)
        if config.gain == 0.0:  # a pure-remnant channel: tf2ss needs a non-zero numerator
            a, b, c, d = np.zeros((1, 1)), np.zeros((1, 1)), np.zeros((1, 1)), np.zeros((1, 1))
        else:
            a, b, c, d, _ = signal.cont2discrete(signal.tf2ss(num, den), dt_s, method="zoh")
        self._a, self._b, self._c, self._d = a, b[:, 0], c[0], float(d[0, 0])
        self._delay_frames = int(round(config.delay_s / dt_s))
        self._rng = rng
        # Remnant: x[k+1] = e x[k] + sqrt(1 - e^2) n[k] keeps unit variance for any bandwidth.
        self._remnant_pole = float(np.exp(-2.0 * np.pi * config.remnant_bandwidth_hz * dt_s))
        self.reset()

    def reset(self) -> None:
        """Zero the state and fill the delay line with zero error."""
        self._x = np.zeros(self._a.shape[0])
        self._line: deque[float] = deque([0.0] * self._delay_frames, maxlen=self._delay_frames + 1)
        self._remnant = 0.0

    def step(self, error: float) -> float:
        """Advance one frame with the current ``error`` and return the control deflection."""
        self._line.append(error)
        delayed = self._line.popleft()
        out = float(self._c @ self._x) + self._d * delayed
        self._x = self._a @ self._x + self._b * delayed
        if self.config.remnant_std > 0.0:
            p = self._remnant_pole
            self._remnant = p * self._remnant + np.sqrt(1.0 - p * p) * self._rng.standard_normal()
            out += self.config.remnant_std * self._remnant
        return out
