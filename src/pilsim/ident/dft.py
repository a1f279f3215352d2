r"""The DFT at one bin and the AGARD AR-144 noise ratio of an analysis window.

A window of N samples that holds exactly k periods has its fundamental in bin k alone, so no
window function is needed:

.. math::

    X(k) = \sum_{n=0}^{N-1} x[n]\, e^{-j 2\pi k n / N}, \qquad c = \tfrac{2}{N} X(k)

Noise and non-linearity (AGARD AR-144): the ratio of the standard deviation of everything in
the output window except the fundamental to the rms of the fundamental,

.. math::

    r = \frac{\sigma\left(y - \bar y - y_1\right)}{\operatorname{rms}(y_1)}, \qquad
    y_1[n] = \operatorname{Re}\left(c_1 e^{j 2\pi k_i n/N}\right), \; c_1 = \tfrac{2}{N} Y(k_i)

which is 0 for a linear, noise-free system and e.g. 0.1 for a 10 % third harmonic. The mean is
excluded (a σ), so an offset of the output does not count as noise.
"""

from __future__ import annotations

import math

import numpy as np

from pilsim.ident.errors import IdentificationError

__all__ = ["fundamental_amplitude", "noise_ratio"]


def fundamental_amplitude(window: np.ndarray, harmonic: int) -> complex:
    r"""Complex amplitude :math:`c = \tfrac{2}{N} X(k)` of the k-th DFT bin of a window.

    For :math:`x[n] = A\cos(2\pi k n/N + \varphi)` this is :math:`A e^{j\varphi}`.
    """
    x = np.asarray(window, dtype=float)
    n = x.size
    if not 0 < 2 * harmonic < n:
        raise IdentificationError(
            f"bin {harmonic} is not between 0 and the Nyquist bin of {n} samples")
    basis = np.exp(-2j * np.pi * harmonic * np.arange(n) / n)
    return complex(2.0 / n * np.sum(x * basis))


def noise_ratio(window: np.ndarray, harmonic: int) -> float:
    """AGARD noise ratio of a window: σ(all but the fundamental) / rms(fundamental).

    Returns ``inf`` when the window has no fundamental at all.
    """
    x = np.asarray(window, dtype=float)
    c = fundamental_amplitude(x, harmonic)
    fund = np.real(c * np.exp(2j * np.pi * harmonic * np.arange(x.size) / x.size))
    rest = x - x.mean() - fund
    rms_fund = abs(c) / math.sqrt(2.0)
    rms_rest = float(np.sqrt(np.mean(rest**2)))
    return rms_rest / rms_fund if rms_fund > 0.0 else math.inf
