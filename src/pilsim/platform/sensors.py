r"""Cabin motion sensors (paper §3.1.1).

* **Platform accelerometers** — from the sensors at the base of the motion platform the motion
  computer derives the specific force and the angular rates at the centroid of the upper joints
  (the moving-frame origin). Here they are computed exactly from the actual motion, in cabin
  axes (the moving frame): :math:`f = R^T(\ddot p - g)` with :math:`g = (0, 0, +g_0)` in the
  z-down inertial frame, so a cabin at rest reads :math:`f_z = -g_0`.
* **Specific force at a point** ``r`` fixed in the cabin (pilot's head, seat):
  :math:`f_r = f + \dot\omega \times r + \omega \times (\omega \times r)`, body rates
  :math:`\omega = E\dot\eta`, :math:`\dot\omega = E\ddot\eta + \dot E\dot\eta`.
* **Seat accelerometer** — 3-axis accelerometer under the captain's seat, read by the test bench
  at 30 Hz (sample-and-hold) and reaching the host 67 ms late (:math:`\tau_2`); white Gaussian
  noise is added to each sample from a seeded generator (same seed, same noise).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pilsim.platform.dynamics import DelayLine, delay_frames
from pilsim.units import G0_MPS2


@dataclass(frozen=True, slots=True)
class CabinMotion:
    """Motion of the cabin of one frame, cabin axes (x forward, y right, z down).

    Attributes
    ----------
    f_origin_cabin_mps2 : tuple of float
        Specific force at the upper-joint centroid.
    omega_cabin_radps : tuple of float
        Body angular rates (p, q, r).
    alpha_cabin_radps2 : tuple of float
        Body angular accelerations.
    """

    f_origin_cabin_mps2: tuple[float, float, float]
    omega_cabin_radps: tuple[float, float, float]
    alpha_cabin_radps2: tuple[float, float, float]

    def specific_force_at(self, point_m: tuple[float, float, float]) -> tuple[float, float, float]:
        """Specific force at a point fixed in the cabin (moving-frame coordinates), cabin axes."""
        fx, fy, fz = self.f_origin_cabin_mps2
        p, q, r = self.omega_cabin_radps
        ap, aq, ar = self.alpha_cabin_radps2
        x, y, z = point_m
        # ω × r, then ω × (ω × r) and α × r, written out: these are 3-vectors of Python floats.
        wx, wy, wz = q * z - r * y, r * x - p * z, p * y - q * x
        return (
            fx + (aq * z - ar * y) + (q * wz - r * wy),
            fy + (ar * x - ap * z) + (r * wx - p * wz),
            fz + (ap * y - aq * x) + (p * wy - q * wx),
        )


def cabin_motion(pose: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray) -> CabinMotion:
    """Specific force at the moving-frame origin and body rates from the pose derivatives."""
    _, _, _, phi, theta, psi = pose.tolist()
    ax, ay, az, ddphi, ddth, ddpsi = acceleration.tolist()
    _, _, _, dphi, dth, dpsi = velocity.tolist()
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    az_g = az - G0_MPS2
    # f = Rᵀ(a − g): columns of R are the cabin axes in inertial coordinates.
    f = (
        cp * ct * ax + sp * ct * ay - st * az_g,
        (cp * st * sf - sp * cf) * ax + (sp * st * sf + cp * cf) * ay + ct * sf * az_g,
        (cp * st * cf + sp * sf) * ax + (sp * st * cf - cp * sf) * ay + ct * cf * az_g,
    )
    omega = (dphi - st * dpsi, cf * dth + sf * ct * dpsi, -sf * dth + cf * ct * dpsi)
    alpha = (
        ddphi - st * ddpsi - ct * dth * dpsi,
        cf * ddth + sf * ct * ddpsi - sf * dphi * dth + (cf * ct * dphi - sf * st * dth) * dpsi,
        -sf * ddth + cf * ct * ddpsi - cf * dphi * dth - (sf * ct * dphi + cf * st * dth) * dpsi,
    )
    return CabinMotion(f, omega, alpha)


@dataclass(frozen=True, slots=True)
class SeatSensorParams:
    """Seat accelerometer: location, delay, sample rate and noise.

    Parameters
    ----------
    position_m : tuple of float
        Sensor location in the moving frame.
    delay_s : float
        Transport delay :math:`\\tau_2` to the host, rounded to whole frames like τ1.
    sample_rate_hz : float
        Test-bench sample rate; between samples the output holds.
    noise_std_mps2 : float
        Standard deviation of the white noise added per axis and sample.
    """

    position_m: tuple[float, float, float]
    delay_s: float
    sample_rate_hz: float
    noise_std_mps2: float


class SeatAccelerometer:
    """Delayed, sampled-and-held, noisy specific force at the seat.

    Parameters
    ----------
    params : SeatSensorParams
    dt_s : float
        Frame period of the loop.
    seed : int
        Seed of the noise generator; :meth:`reset` restarts the same noise sequence.
    """

    __slots__ = ("_delay", "_held", "_phase", "_rng", "_seed", "_step_phase", "_noise", "params")

    def __init__(self, params: SeatSensorParams, dt_s: float, seed: int) -> None:
        if params.sample_rate_hz <= 0.0 or params.noise_std_mps2 < 0.0:
            raise ValueError("sample_rate_hz must be > 0 and noise_std_mps2 >= 0")
        self.params = params
        self._seed = int(seed)
        self._step_phase = dt_s * params.sample_rate_hz
        self._noise = float(params.noise_std_mps2)
        self._delay = DelayLine(delay_frames(params.delay_s, dt_s), np.array((0.0, 0.0, -G0_MPS2)))
        self.reset()

    def reset(self) -> None:
        """Restart: line filled with the reading at rest, fresh generator from the seed."""
        self._delay.reset()
        self._rng = np.random.default_rng(self._seed)
        self._held = np.array((0.0, 0.0, -G0_MPS2))
        self._phase = 1.0  # a sample is due at the first frame

    @property
    def delay_frames(self) -> int:
        """Delay of the sensor path in whole frames."""
        return self._delay.n_frames

    def step(self, f_true_mps2: tuple[float, float, float]) -> np.ndarray:
        """Feed this frame's true specific force at the sensor; return the reading (copy)."""
        delayed = self._delay.push(f_true_mps2)
        # Sample when a whole sample period has accumulated; the tolerance keeps 120/30 exact.
        if self._phase >= 1.0 - 1e-9:
            self._phase -= 1.0
            self._held = (
                delayed + self._noise * self._rng.standard_normal(3) if self._noise else delayed
            )
        self._phase += self._step_phase
        return self._held.copy()
