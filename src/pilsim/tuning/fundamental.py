r"""The complex amplitude at a known frequency over a window of (nearly) whole periods.

OMCT frequencies are given in rad/s (0.1 ... 15.85), so a window of whole periods is a whole
number of samples only to the nearest sample. The DFT at the fundamental is therefore taken in
its least-squares form: the window is projected on :math:`\cos\omega t`, :math:`\sin\omega t`
and a constant,

.. math::

    x[n] \approx a\cos\omega t_n + b\sin\omega t_n + d, \qquad c = a - j b ,

so that :math:`x = \operatorname{Re}(c\,e^{j\omega t})`. When the window holds exactly k periods
this equals :func:`pilsim.ident.fundamental_amplitude` (:math:`c = \tfrac{2}{N}X(k)`, the bin of
the DFT); otherwise it is still exact for a sinusoid plus offset, with no leakage. The noise
ratio is the AGARD one of :func:`pilsim.ident.noise_ratio`: the standard deviation of what the
fit leaves over the rms of the fundamental.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["fit_fundamental"]


def fit_fundamental(window: np.ndarray, omega_radps: float, time_s: np.ndarray) -> tuple[complex, float]:
    """Complex amplitude at ``omega_radps`` and AGARD noise ratio of a window.

    Parameters
    ----------
    window : ndarray, shape (n,)
    omega_radps : float
    time_s : ndarray, shape (n,)
        Sample times; the phase of ``c`` refers to ``t = 0``.

    Returns
    -------
    c : complex
        :math:`x \\approx \\operatorname{Re}(c e^{j\\omega t})` + offset.
    noise_ratio : float
        ``inf`` without a fundamental.
    """
    x = np.asarray(window, dtype=float)
    t = np.asarray(time_s, dtype=float)
    if x.shape != t.shape or x.ndim != 1 or x.size < 4:
        raise ValueError(f"window and time_s must be 1-D of equal length >= 4, got {x.shape}, {t.shape}")
    basis = np.column_stack([np.cos(omega_radps * t), np.sin(omega_radps * t), np.ones_like(t)])
    coef, *_ = np.linalg.lstsq(basis, x, rcond=None)
    a, b, _ = coef
    rest = x - basis @ coef
    rms_fund = math.hypot(a, b) / math.sqrt(2.0)
    rms_rest = float(np.sqrt(np.mean(rest**2)))
    return complex(a, -b), (rms_rest / rms_fund if rms_fund > 0.0 else math.inf)
