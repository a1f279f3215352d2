r"""Motion drive safety logic, part 2: the governor that bounds the actual motion.

The governor chooses, each frame, the pose acceleration that is integrated into the actual
pose, so that no DOF excursion/velocity/acceleration limit and no leg stroke/velocity/
acceleration limit is ever exceeded — whatever the servo asks for.

Why the limits always hold
--------------------------
**Braking law.** From velocity ``q̇`` the planned stop is a *straight-line* deceleration of all
DOFs together: ``q̈_b = −q̇ / max(T, Δt)`` with ``T = max_j |q̇_j| / a_b,j`` and
``a_b = braking_fraction · A`` (so no DOF decelerates harder than ``a_b,j``). Each step scales the
velocity by the same factor, so the pose moves along ``q + λ·q̇``; the stop lies at most
:math:`\Lambda = T/2 + \Delta t^2/(8T)` (``Δt/2`` if ``T ≤ Δt``) along it (exact integration of
the discrete steps).

**Bounds along the braking path.** Along ``q + λ·q̇`` the leg rate ``g_i(λ) = J_i(q + λq̇)·q̇``
changes at the rate ``b_i(q + λq̇, q̇)`` — the velocity part of ``L̈ = J·q̈ + b`` — and
:math:`|b_i| \le B = r_P(|\dot\theta\dot\psi| + |\dot\phi|(|\dot\theta|+|\dot\psi|) + w^2)
+ (|v| + r_P w)^2 / L_{min}` with ``w = Σ|η̇|`` (because ``|ω| ≤ w``,
``|Ṫη̇| ≤ |θ̇ψ̇| + |φ̇|(|θ̇|+|ψ̇|)`` and ``|l̇| ≤ |v| + r_P|ω|``). Hence, during the stop:

* leg length :math:`L_i + \Lambda\max(\dot L_i, 0) + \Lambda^2 B/2 \le L_{max}` (and the mirror
  for ``L_min``),
* leg rate :math:`|\dot L_i| + \Lambda B \le V_{leg}`,
* leg acceleration :math:`(|\dot L_i| + \Lambda B)/\max(T, \Delta t) + B \le A_{leg}`,
* DOF excursion: ``|q + Λ·q̇| ≤ X`` (the path is straight, the box convex).

A state passing these checks is called *safe*. Substituting one braking step shows that every
left-hand side above does not grow along the braking manoeuvre (``B`` is quadratic in ``q̇``, the
remaining path is a sub-segment of the old one), so **the braking step of a safe state leads to a
safe state**.

**Per frame.** The candidates are ``q̈(s) = q̈_b + s·(q̈_dof − q̈_b)``, ``s ∈ [0, 1]``, where
``q̈_dof`` is the servo demand clipped per DOF to ``|q̈| ≤ A``, ``|q̇ + q̈Δt| ≤ V`` and a per-DOF
braking-distance condition (closed form; it makes the full candidate likely to pass). ``q̈_b``
meets the same DOF bounds, so every convex combination does. Leg accelerations at the start of
the frame are affine in ``s``, so the largest admissible ``s`` is computed exactly. The end state
of the candidate is checked exactly (leg lengths, rates, accelerations) plus the braking-path
bounds; if it fails, ``s`` is halved up to five times, and ``s = 0`` (the braking step) is safe
by the property above. By induction from the neutral pose at rest, the platform stays safe.

The governor enforces the physical limits shrunk by ``margin`` (1 % by default), so rounding and
the motion between frames stay inside the physical limits, which the tests check.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pilsim.platform.kinematics import SinglePoseKinematics
from pilsim.platform.limits import PlatformLimits
from pilsim.platform.safety import Intervention

#: Scale factors of the step tried in turn (largest first); 0 is the braking step.
_SCALES = (1.0, 0.5, 0.25, 0.125, 0.0625, 0.0)


@dataclass(frozen=True, slots=True)
class GovernorParams:
    """Parameters of :class:`MotionGovernor`.

    Parameters
    ----------
    limits : PlatformLimits
        The limits the governor enforces (the physical ones shrunk by the safety margin).
    braking_acceleration : ndarray, shape (6,)
        Per-DOF deceleration budget of the planned stop (≤ ``limits.acceleration``).
    upper_joint_radius_m : float
        Largest ``|P_i|`` of the geometry.
    dt_s : float
        Frame period.
    """

    limits: PlatformLimits
    braking_acceleration: np.ndarray
    upper_joint_radius_m: float
    dt_s: float


class MotionGovernor:
    """Limit the acceleration of the actual motion so that every limit always holds.

    Stateless: the platform passes the current actual state and its leg terms. See the module
    docstring for the argument.

    Parameters
    ----------
    params : GovernorParams
    kinematics : SinglePoseKinematics
        Per-frame kinematics of the platform geometry.
    """

    def __init__(self, params: GovernorParams, kinematics: SinglePoseKinematics) -> None:
        lim = params.limits
        dt = params.dt_s
        ab = np.asarray(params.braking_acceleration, dtype=float)
        if np.any(ab <= 0.0) or np.any(ab > lim.acceleration):
            raise ValueError("braking acceleration must be in (0, acceleration limit]")
        self._kin = kinematics
        self._dt = dt
        self._half_dt = 0.5 * dt
        self._dt_sq = dt * dt
        self._inv_dt = 1.0 / dt
        self._ab_inv = (1.0 / ab).tolist()
        self._ab12 = np.concatenate((ab, ab))
        self._two_over_ab12 = 2.0 / self._ab12
        self._x = lim.excursion
        self._x12 = np.concatenate((lim.excursion, lim.excursion))
        self._v12 = np.concatenate((lim.velocity, lim.velocity))
        self._a12 = np.concatenate((lim.acceleration, lim.acceleration))
        self._lmin = lim.leg_min_length_m
        self._lmax = lim.leg_max_length_m
        self._vleg = lim.leg_velocity_mps
        self._aleg = lim.leg_acceleration_mps2
        self._rp = float(params.upper_joint_radius_m)

    def stop_time(self, velocity: np.ndarray) -> float:
        """``T = max_j |q̇_j| / a_b,j``: duration of the planned stop at full deceleration budget."""
        return max(abs(v) * k for v, k in zip(velocity.tolist(), self._ab_inv, strict=True))

    def braking_action(self, velocity: np.ndarray) -> np.ndarray:
        """Straight-line braking acceleration ``−q̇ / max(T, Δt)``."""
        return velocity * (-1.0 / max(self.stop_time(velocity), self._dt))

    def step(
        self,
        pose: np.ndarray,
        velocity: np.ndarray,
        accel_des: np.ndarray,
        jacobian: np.ndarray,
        bias: np.ndarray,
        counts: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple[np.ndarray, ...], np.ndarray]:
        """Choose the acceleration of this frame and integrate the actual state.

        Parameters
        ----------
        pose, velocity : ndarray, shape (6,)
            Actual state at the start of the frame (a safe state).
        accel_des : ndarray, shape (6,)
            Acceleration the servo asks for.
        jacobian, bias : ndarray
            Leg terms of the current state (``L̈ = J·q̈ + bias``).
        counts : ndarray of int, shape (N_INTERVENTIONS,)
            Incremented in place by kind of intervention.

        Returns
        -------
        accel : ndarray, shape (6,)
            Acceleration applied over the frame.
        pose_next, velocity_next : ndarray, shape (6,)
            State at the end of the frame (exact integration of constant acceleration).
        terms_next : tuple
            ``(leg_length_m, jacobian, leg_rate_mps, bias_mps2)`` at the end of the frame.
        leg_accel_next : ndarray, shape (6,)
            Leg accelerations at the end of the frame for ``accel``.
        """
        dt = self._dt
        a_b = self.braking_action(velocity)
        a_dof = self._dof_clip(pose, velocity, accel_des, a_b, counts)
        delta = a_dof - a_b
        s_max = 1.0
        lim = self._aleg
        lddot = (jacobian @ a_dof + bias).tolist()
        if max(lddot) > lim or min(lddot) < -lim:
            s_max = self._leg_accel_scale(jacobian @ a_b + bias, jacobian @ delta)
            counts[Intervention.ACTUATOR_ACCELERATION] += 1
        for scale in _SCALES:
            accel = a_b + (s_max * scale) * delta
            pose_next = pose + velocity * dt + accel * (0.5 * dt * dt)
            vel_next = velocity + accel * dt
            terms = self._kin.terms(pose_next, vel_next)
            lddot_next = terms[1] @ accel + terms[3]
            verdict = self._check(pose_next, vel_next, terms, lddot_next)
            if verdict is None:
                return accel, pose_next, vel_next, terms, lddot_next
            if scale == 1.0:
                counts[verdict] += 1
        # Not expected: the braking step of a safe state is safe. Apply it anyway.
        counts[Intervention.INFEASIBLE] += 1
        return accel, pose_next, vel_next, terms, lddot_next

    # -- per-DOF interval -------------------------------------------------------------------

    def _dof_clip(
        self,
        pose: np.ndarray,
        velocity: np.ndarray,
        accel_des: np.ndarray,
        a_b: np.ndarray,
        counts: np.ndarray,
    ) -> np.ndarray:
        # Both directions at once: rows 0..5 bound +q̈, rows 6..11 bound −q̈ (mirrored state).
        xs = np.concatenate((pose, -pose))
        vs = np.concatenate((velocity, -velocity))
        # Largest next velocity from which this DOF alone still stops (at a_b) inside X:
        # u²/(2 a_b) + u·Δt = X − q − q̇·Δt/2. A negative right side gives u = 0.
        room = np.maximum(self._x12 - xs - vs * self._half_dt, 0.0)
        u_exc = self._ab12 * (np.sqrt(self._dt_sq + room * self._two_over_ab12) - self._dt)
        upper = np.minimum(self._a12, (np.minimum(self._v12, u_exc) - vs) * self._inv_dt)
        hi, lo = upper[:6], -upper[6:]
        a = np.minimum(np.maximum(accel_des, lo), hi)
        if (a != accel_des).any():
            bad = lo > hi
            if bad.any():
                # The per-DOF excursion clause can empty the interval near the limit; braking
                # is always admissible for the velocity and acceleration clauses.
                a = np.where(bad, a_b, a)
            side = np.concatenate((accel_des > hi, accel_des < lo))
            by_vel = (self._v12 - vs) * self._inv_dt
            by_exc = (u_exc - vs) * self._inv_dt
            kind = np.argmin(np.stack((self._a12, by_vel, by_exc)), axis=0)[side]
            counts[Intervention.DOF_ACCELERATION] += int(np.count_nonzero(kind == 0))
            counts[Intervention.DOF_VELOCITY] += int(np.count_nonzero(kind == 1))
            counts[Intervention.DOF_EXCURSION] += int(np.count_nonzero(kind == 2))
        return a

    # -- actuator checks --------------------------------------------------------------------

    def _leg_accel_scale(self, l_brake: np.ndarray, slope: np.ndarray) -> float:
        """Largest ``s ∈ [0, 1]`` with ``|l_brake + s·slope| ≤ A_leg`` for every leg."""
        lim = self._aleg
        with np.errstate(divide="ignore", invalid="ignore"):
            room = np.where(slope > 0.0, (lim - l_brake) / slope, (-lim - l_brake) / slope)
        room = np.where(slope == 0.0, np.inf, room)
        return float(min(max(np.min(room), 0.0), 1.0))

    def _check(
        self,
        pose: np.ndarray,
        vel: np.ndarray,
        terms: tuple[np.ndarray, ...],
        lddot: np.ndarray,
    ) -> Intervention | None:
        """``None`` if the end state is safe, else the kind of limit that failed."""
        length, _, rate, _ = terms
        # Python reductions: on six values they are several times cheaper than numpy's.
        lengths, rates, accs = length.tolist(), rate.tolist(), lddot.tolist()
        if min(lengths) < self._lmin or max(lengths) > self._lmax:
            return Intervention.ACTUATOR_BRAKING
        if max(rates) > self._vleg or min(rates) < -self._vleg:
            return Intervention.ACTUATOR_BRAKING
        if max(accs) > self._aleg or min(accs) < -self._aleg:
            return Intervention.ACTUATOR_BRAKING
        v = vel.tolist()
        stop_t = max(abs(u) * k for u, k in zip(v, self._ab_inv, strict=True))
        dt = self._dt
        lam = 0.5 * stop_t + dt * dt / (8.0 * stop_t) if stop_t > dt else 0.5 * dt
        # Both ends of the straight stopping path inside the DOF box (the box is convex).
        ends = np.abs(np.concatenate((pose, pose + lam * vel))) - self._x12
        if max(ends.tolist()) > 0.0:
            return Intervention.DOF_EXCURSION
        if stop_t == 0.0:
            return None
        rp = self._rp
        w1, w2, w3 = abs(v[3]), abs(v[4]), abs(v[5])
        w_sum = w1 + w2 + w3
        v_t = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
        bound_b = (
            rp * (w2 * w3 + w1 * (w2 + w3) + w_sum * w_sum) + (v_t + rp * w_sum) ** 2 / self._lmin
        )
        drift = 0.5 * lam * lam * bound_b
        reach_up = max((length + lam * np.maximum(rate, 0.0)).tolist()) + drift
        reach_down = min((length + lam * np.minimum(rate, 0.0)).tolist()) - drift
        if reach_up > self._lmax or reach_down < self._lmin:
            return Intervention.ACTUATOR_BRAKING
        rate_bound = max(abs(r) for r in rates) + lam * bound_b
        if rate_bound > self._vleg:
            return Intervention.ACTUATOR_BRAKING
        if rate_bound / max(stop_t, dt) + bound_b > self._aleg:
            return Intervention.ACTUATOR_BRAKING
        return None
