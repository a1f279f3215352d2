r"""Total system response of a cueing channel on the platform (paper Eq. 8).

.. math::

    H(j\omega) = H_{cueing}(j\omega)\,H_{platform}(j\omega), \qquad
    H_{cueing}(s) = k\,K\frac{s^n}{s^n + a_{n-1}s^{n-1} + \dots + a_0}

:math:`H_{cueing}` is the analytic linear path of :func:`pilsim.cueing.channel_transfer_function`
(limiter, adaptive gain and tilt coordination off: the paper's §4.3 example also neglects the
tilt channel); :math:`H_{platform}` a :class:`~pilsim.tuning.platform_df.PlatformResponse`.
"""

from __future__ import annotations

import numpy as np

from pilsim.cueing import CueingParameters, channel_transfer_function
from pilsim.cueing.filters import highpass_transfer_function
from pilsim.cueing.parameters import HighPassParameters
from pilsim.scenario.cueing import CueingConfig, HighPassConfig
from pilsim.tuning.platform_df import PlatformResponse

__all__ = ["cueing_response", "highpass_response", "total_response"]


def _evaluate(num: np.ndarray, den: np.ndarray, frequency_hz: np.ndarray) -> np.ndarray:
    s = 2j * np.pi * np.asarray(frequency_hz, dtype=float)
    return np.polyval(num, s) / np.polyval(den, s)


def cueing_response(
    cueing: CueingConfig | CueingParameters, channel: str, frequency_hz: np.ndarray
) -> np.ndarray:
    """:math:`H_{cueing}(j 2\\pi f)` of a channel: input to platform acceleration (linear) or
    body rate to Euler rate (angular), dimensionless."""
    num, den = channel_transfer_function(cueing, channel)
    return _evaluate(num, den, frequency_hz)


def highpass_response(
    highpass: HighPassConfig, frequency_hz: np.ndarray, *, scale: float = 1.0
) -> np.ndarray:
    """Response of a stand-alone high-pass (e.g. a reference filter) times a channel scale."""
    params = HighPassParameters(gain=float(highpass.gain), denominator=highpass.denominator)
    num, den = highpass_transfer_function(params, scale=scale)
    return _evaluate(num, den, frequency_hz)


def total_response(
    cueing: CueingConfig | CueingParameters,
    channel: str,
    platform: PlatformResponse,
    frequency_hz: np.ndarray,
) -> np.ndarray:
    """:math:`H_{cueing} \\cdot H_{platform}` at ``frequency_hz`` (paper Eq. 8)."""
    f = np.asarray(frequency_hz, dtype=float)
    return cueing_response(cueing, channel, f) * platform.at(f)
