r"""Kinds of motion signal and their conversion at one frequency.

A sinusoid of complex amplitude :math:`X_p` in position has the complex amplitudes
:math:`X_v = j\omega X_p` in velocity and :math:`X_a = (j\omega)^2 X_p` in acceleration. The
describing functions need this because the quantity that is commanded (e.g. a cockpit
acceleration) is often not the quantity that is measured (platform acceleration) or the one that
the response should relate (paper §3.1.2: "direct position and angular rate commands have to be
derived before computing the DFT of the input").
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np

__all__ = ["SignalKind", "kind_conversion_factor"]


class SignalKind(IntEnum):
    """Derivative order of a motion signal (linear: m, m/s, m/s²; angular: rad, rad/s, rad/s²)."""

    POSITION = 0
    VELOCITY = 1
    ACCELERATION = 2

    @property
    def order(self) -> int:
        """Number of time derivatives of the position."""
        return int(self.value)


def kind_conversion_factor(
    frequency_hz: np.ndarray | float, from_kind: SignalKind, to_kind: SignalKind
) -> np.ndarray:
    r"""Factor that turns the complex amplitude of a ``from_kind`` sinusoid into ``to_kind``.

    .. math::

        X_{to} = (j\omega)^{\,n_{to} - n_{from}} \, X_{from}, \qquad \omega = 2\pi f

    with :math:`n` the derivative order of each kind. Exact for a sinusoid (also for its
    samples: the DFT at the fundamental picks the complex amplitude of the continuous signal).

    Parameters
    ----------
    frequency_hz : float or ndarray
        Frequency of the sinusoid; must be positive when the orders differ.
    from_kind, to_kind : SignalKind

    Returns
    -------
    ndarray of complex
        Same shape as ``frequency_hz``.
    """
    f = np.asarray(frequency_hz, dtype=float)
    power = to_kind.order - from_kind.order
    if power == 0:
        return np.ones_like(f, dtype=complex)
    return (2j * np.pi * f) ** power
