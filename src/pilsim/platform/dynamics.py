r"""Command-path delay and servo dynamics of the platform (paper §3.1.3, FIG 11, Eq. 9).

The platform responds to a pose command through a transport delay :math:`\tau_1` and a
second-order servo per DOF (or, optionally, per actuator):

.. math::

    H_p(s) = e^{-s\tau_1}\,\frac{\omega_n^2}{s^2 + 2\zeta\omega_n s + \omega_n^2} .

The paper measured :math:`\tau_1 = 34` ms (half the 68 ms round trip) and platform describing
functions with "significant resonance peaks around the breaking frequency of 0.9 Hz" in surge and
sway (FIG 11). The default :math:`\omega_n = 2\pi \cdot 1.0` rad/s, :math:`\zeta = 0.35` puts the
magnitude peak of the second-order model at
:math:`f_r = f_n\sqrt{1 - 2\zeta^2} = 0.87` Hz with
:math:`|H|_{max} = 1/(2\zeta\sqrt{1-\zeta^2}) = 1.52` (+3.7 dB) and 90° of lag at 1 Hz; both
parameters are meant to be re-fitted to measured describing functions (paper §3.2.2).

Discretisation: the delay is a whole number of frames, ``round(τ1/Δt)`` rounded half up
(34 ms at 120 Hz → 4 frames = 33.3 ms; at 60 Hz → 2 frames). The servo acceleration
:math:`\ddot q = k_e (q_{ref} - q) - k_v \dot q` is evaluated at the start of a frame and held
over it (the safety governor limits exactly this acceleration), and the pose is integrated
exactly for a constant acceleration. The gains are *pole-matched*: :math:`k_e, k_v` are chosen
so that this frame update has exactly the poles :math:`e^{s_{1,2}\Delta t}` of the continuous
servo (:meth:`ServoParams.discrete_gains`), which keeps the resonance frequency and peak of the
discrete model on the analytic ones; the hold adds about half a frame of lag.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np


class ServoMode(Enum):
    """Where the second-order servo acts."""

    DOF = "dof"
    """One servo per pose DOF (default; the describing functions of paper FIG 11 are per DOF)."""
    ACTUATOR = "actuator"
    """One servo per leg; leg accelerations are mapped to pose accelerations by the Jacobian."""


def delay_frames(delay_s: float, dt_s: float) -> int:
    """Whole frames of a delay: ``round(delay_s/dt_s)`` with halves rounded up."""
    if delay_s < 0.0 or dt_s <= 0.0:
        raise ValueError(f"need delay_s >= 0 and dt_s > 0, got {delay_s}, {dt_s}")
    # The small epsilon keeps e.g. 0.025/0.005 = 4.999999 from rounding the wrong way.
    return int(math.floor(delay_s / dt_s + 0.5 + 1e-9))


@dataclass(frozen=True, slots=True)
class ServoParams:
    """Second-order servo per DOF or per actuator.

    Parameters
    ----------
    mode : ServoMode
    natural_frequency_radps : ndarray, shape (6,)
        :math:`\\omega_n` per DOF (surge…yaw) or per leg.
    damping_ratio : ndarray, shape (6,)
        :math:`\\zeta`.
    """

    mode: ServoMode
    natural_frequency_radps: np.ndarray
    damping_ratio: np.ndarray

    def __post_init__(self) -> None:
        wn = np.array(self.natural_frequency_radps, dtype=float)
        zeta = np.array(self.damping_ratio, dtype=float)
        if wn.shape != (6,) or zeta.shape != (6,) or np.any(wn <= 0.0) or np.any(zeta <= 0.0):
            raise ValueError(
                "natural_frequency_radps and damping_ratio must be six positive values"
            )
        wn.setflags(write=False)
        zeta.setflags(write=False)
        object.__setattr__(self, "natural_frequency_radps", wn)
        object.__setattr__(self, "damping_ratio", zeta)

    @property
    def stiffness(self) -> np.ndarray:
        """:math:`\\omega_n^2` (1/s²)."""
        return self.natural_frequency_radps**2

    @property
    def damping(self) -> np.ndarray:
        """:math:`2\\zeta\\omega_n` (1/s)."""
        return 2.0 * self.damping_ratio * self.natural_frequency_radps

    def discrete_gains(self, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
        r"""Pole-matched gains ``(k_e, k_v)`` for the constant-acceleration frame update.

        The update ``e⁺ = e + ė·Δt + q̈·Δt²/2``, ``ė⁺ = ė + q̈·Δt`` with ``q̈ = −k_e e − k_v ė``
        has trace ``2 − k_vΔt − k_eΔt²/2`` and determinant ``1 − k_vΔt + k_eΔt²/2``; equating
        them with those of the exact transition matrix, :math:`\mathrm{tr}\,\Phi =
        2e^{-\zeta\omega_n\Delta t}\cos(\omega_d\Delta t)` (``cosh`` when overdamped) and
        :math:`\det\Phi = e^{-2\zeta\omega_n\Delta t}`, gives
        :math:`k_e = (1 - \mathrm{tr}\,\Phi + \det\Phi)/\Delta t^2`,
        :math:`k_v = (3 - \mathrm{tr}\,\Phi - \det\Phi)/(2\Delta t)`. Both tend to
        :math:`\omega_n^2` and :math:`2\zeta\omega_n` as ``Δt → 0``.
        """
        wn, zeta = self.natural_frequency_radps, self.damping_ratio
        sigma = zeta * wn * dt_s
        disc = (1.0 - zeta**2).astype(complex)
        wd_dt = wn * dt_s * np.sqrt(disc)
        trace = 2.0 * np.exp(-sigma) * np.real(np.cos(wd_dt))
        det = np.exp(-2.0 * sigma)
        k_e = (1.0 - trace + det) / dt_s**2
        k_v = (3.0 - trace - det) / (2.0 * dt_s)
        return k_e, k_v

    def frequency_response(self, omega_radps: np.ndarray) -> np.ndarray:
        """Continuous servo response :math:`H(j\\omega)`, shape ``(len(omega), 6)`` (no delay)."""
        s = 1j * np.asarray(omega_radps, dtype=float)[:, None]
        wn, zeta = self.natural_frequency_radps, self.damping_ratio
        return wn**2 / (s * s + 2.0 * zeta * wn * s + wn**2)

    def resonance(self) -> tuple[np.ndarray, np.ndarray]:
        r"""Analytic magnitude peak: frequency (rad/s) and :math:`|H|` per channel.

        :math:`\omega_r = \omega_n\sqrt{1-2\zeta^2}`,
        :math:`|H|_{max} = 1/(2\zeta\sqrt{1-\zeta^2})` for :math:`\zeta < 1/\sqrt2`; a channel
        without a peak reports frequency 0 and magnitude 1.
        """
        wn, zeta = self.natural_frequency_radps, self.damping_ratio
        peaked = zeta < 1.0 / math.sqrt(2.0)
        z = np.where(peaked, zeta, 0.5)
        freq = np.where(peaked, wn * np.sqrt(1.0 - 2.0 * z**2), 0.0)
        mag = np.where(peaked, 1.0 / (2.0 * z * np.sqrt(1.0 - z**2)), 1.0)
        return freq, mag


def servo_acceleration(
    gains: tuple[np.ndarray, np.ndarray],
    reference: np.ndarray,
    pose: np.ndarray,
    velocity: np.ndarray,
) -> np.ndarray:
    """DOF-space servo: ``q̈ = k_e(q_ref − q) − k_v q̇`` with gains from ``discrete_gains``."""
    return gains[0] * (reference - pose) - gains[1] * velocity


def servo_acceleration_actuator(
    gains: tuple[np.ndarray, np.ndarray],
    reference_length_m: np.ndarray,
    leg_length_m: np.ndarray,
    leg_rate_mps: np.ndarray,
    jacobian: np.ndarray,
    bias: np.ndarray,
) -> np.ndarray:
    """Actuator-space servo mapped to the pose: solve ``J·q̈ + bias = L̈_servo``.

    ``L̈_servo = k_e(L_ref − L) − k_v L̇`` per leg. The pose stays the integrated state, so no
    forward kinematics is needed per frame.
    """
    lddot = gains[0] * (reference_length_m - leg_length_m) - gains[1] * leg_rate_mps
    return np.linalg.solve(jacobian, lddot - bias)


class DelayLine:
    """Fixed delay of a vector signal by a whole number of frames (ring buffer).

    Parameters
    ----------
    n_frames : int
        Delay; 0 passes the input straight through.
    initial : ndarray
        Value the line is filled with (the output during the first ``n_frames`` frames).
    """

    __slots__ = ("_buffer", "_index", "_initial", "n_frames")

    def __init__(self, n_frames: int, initial: np.ndarray) -> None:
        if n_frames < 0:
            raise ValueError(f"n_frames must be >= 0, got {n_frames}")
        self.n_frames = int(n_frames)
        self._initial = np.array(initial, dtype=float)
        self._buffer = np.empty((self.n_frames + 1,) + self._initial.shape)
        self._index = 0
        self.reset()

    def reset(self) -> None:
        """Fill the line with its initial value."""
        self._buffer[:] = self._initial
        self._index = 0

    def push(self, value: np.ndarray) -> np.ndarray:
        """Insert this frame's value and return the one from ``n_frames`` frames ago (a copy)."""
        self._buffer[self._index] = value
        self._index = (self._index + 1) % (self.n_frames + 1)
        return self._buffer[self._index].copy()
