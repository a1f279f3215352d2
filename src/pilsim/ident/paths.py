r"""Combining and separating signal paths of describing functions (paper Eq. 8-10).

The total describing function of a channel is the cueing algorithm in series with the platform,
:math:`H_{ca+p} = H_{ca} H_p` (Eq. 8), seen through the command delay,
:math:`H_{ca+p,eff} = e^{-s\tau_1} H_{ca} H_p` (Eq. 9). A platform path that cannot be excited
alone (the angular channels) follows from the measured total and the cueing model (Eq. 10).
"""

from __future__ import annotations

import numpy as np

from pilsim.ident.describing import DescribingFunction
from pilsim.ident.errors import IdentificationError

__all__ = ["cascade", "platform_from_cascade", "remove_delay"]


def _same_frequencies(a: DescribingFunction, b: DescribingFunction) -> None:
    if a.frequency_hz.shape != b.frequency_hz.shape or not np.allclose(
            a.frequency_hz, b.frequency_hz, rtol=1e-9, atol=0.0):
        raise IdentificationError("describing functions are at different frequencies")


def remove_delay(df: DescribingFunction, delay_s: float) -> DescribingFunction:
    r"""Remove a known pure delay: :math:`H = H_{eff}\, e^{+j\omega\tau}` (paper Eq. 9)."""
    h = df.response * np.exp(2j * np.pi * df.frequency_hz * delay_s)
    return DescribingFunction.from_response(df.frequency_hz, h, noise_ratio=df.noise_ratio,
                                            input_noise_ratio=df.input_noise_ratio)


def cascade(first: DescribingFunction, second: DescribingFunction) -> DescribingFunction:
    r"""Series connection :math:`H_{ca+p} = H_{ca} \cdot H_p` (paper Eq. 8).

    Noise ratios are those of ``second`` (the output end of the chain).
    """
    _same_frequencies(first, second)
    return DescribingFunction.from_response(
        first.frequency_hz, first.response * second.response,
        noise_ratio=second.noise_ratio, input_noise_ratio=first.input_noise_ratio)


def platform_from_cascade(
    total: DescribingFunction, cueing: DescribingFunction | np.ndarray
) -> DescribingFunction:
    r"""Platform part of a cascade that cannot be excited alone (paper Eq. 10).

    .. math::

        H_p = H_{ca}^{-1} \cdot H_{ca+p}

    Parameters
    ----------
    total : DescribingFunction
        :math:`H_{ca+p}`, measured (e.g. angular channels through the cueing algorithm).
    cueing : DescribingFunction or ndarray of complex
        :math:`H_{ca}` at the same frequencies, from the cueing model (e.g. its analytic
        transfer function or :func:`identify` on the cueing block alone).

    Returns
    -------
    DescribingFunction
        With the noise ratios of ``total`` (the measurement).
    """
    if isinstance(cueing, DescribingFunction):
        _same_frequencies(total, cueing)
        h_ca = cueing.response
    else:
        h_ca = np.asarray(cueing, dtype=complex).ravel()
        if h_ca.shape != total.response.shape:
            raise IdentificationError(
                f"H_ca has {h_ca.size} values, H_ca+p has {total.response.size}")
    if np.any(h_ca == 0.0) or np.any(~np.isfinite(h_ca)):
        raise IdentificationError("H_ca must be finite and non-zero at every test frequency")
    return DescribingFunction.from_response(
        total.frequency_hz, total.response / h_ca,
        noise_ratio=total.noise_ratio, input_noise_ratio=total.input_noise_ratio)
