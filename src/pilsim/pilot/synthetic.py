"""The synthetic pilot: compensatory bank, pitch and yaw loops built on the precision model."""

from __future__ import annotations

import math

import numpy as np

from pilsim.pilot.precision import PrecisionPilotChannel
from pilsim.scenario.pilot import PitchMode, SyntheticPilotConfig, YawMode
from pilsim.signals import AircraftMotion, Controls


class SyntheticPilot:
    """A multi-axis compensatory pilot (crossover / precision model).

    - roll: bank-angle hold with aileron, error ``phi_target - phi``;
    - pitch: pitch-attitude hold at the trim attitude, or altitude hold through a pitch target
      ``theta_trim + k_h (h_trim - h)``, with elevator;
    - yaw: yaw damper (error ``-r``) or heading hold at the trim heading, with rudder.

    With ``motion_feedback_s > 0`` a loop's error also takes ``-T_m * omega_perceived``: the
    pilot senses the rate in the *simulator* (perceived by the vestibular model), so the cueing
    changes how the pilot flies.

    Parameters
    ----------
    config : SyntheticPilotConfig
    dt_s : float
        Frame period.
    seed : int
        Seed of the remnant.
    trim : AircraftMotion
        The trimmed state whose attitude, altitude and heading are held.
    """

    def __init__(self, config: SyntheticPilotConfig, dt_s: float, seed: int, trim: AircraftMotion) -> None:
        self.config = config
        rng = np.random.default_rng(seed)
        # One stream per loop, so enabling a loop does not change another loop's remnant.
        streams = rng.spawn(3)
        self._roll = PrecisionPilotChannel(config.roll, dt_s, streams[0])
        self._pitch = PrecisionPilotChannel(config.pitch, dt_s, streams[1])
        self._yaw = PrecisionPilotChannel(config.yaw, dt_s, streams[2])
        self._bank_target_rad = math.radians(config.roll.target_bank_deg)
        self._theta_trim_rad = float(trim.attitude_rad[1])
        self._psi_trim_rad = float(trim.attitude_rad[2])
        self._h_trim_m = trim.altitude_m

    def reset(self) -> None:
        """Reset every loop."""
        for channel in (self._roll, self._pitch, self._yaw):
            channel.reset()

    def step(self, time_s: float, frame: object) -> Controls:
        """Controls for this frame from the last frame's motion (and perceived simulator rates)."""
        motion: AircraftMotion | None = getattr(frame, "motion", None)
        if motion is None:
            return Controls()
        perceived = getattr(frame, "perceived_sim_omega_radps", None)
        p_hat, q_hat, r_hat = (0.0, 0.0, 0.0) if perceived is None else (float(v) for v in perceived)
        phi, theta, psi = (float(v) for v in motion.attitude_rad)
        cfg = self.config
        aileron = elevator = rudder = 0.0
        if cfg.roll.enabled:
            error = self._bank_target_rad - phi - cfg.roll.motion_feedback_s * p_hat
            aileron = self._roll.step(error)
        if cfg.pitch.enabled:
            target = self._theta_trim_rad
            if cfg.pitch.mode is PitchMode.ALTITUDE:
                target += cfg.pitch.altitude_gain_radpm * (self._h_trim_m - motion.altitude_m)
            elevator = self._pitch.step(target - theta - cfg.pitch.motion_feedback_s * q_hat)
        if cfg.yaw.enabled:
            if cfg.yaw.mode is YawMode.DAMPER:
                error = -float(motion.omega_body_radps[2])
            else:
                error = math.remainder(self._psi_trim_rad - psi, 2.0 * math.pi)
            rudder = self._yaw.step(error - cfg.yaw.motion_feedback_s * r_hat)
        return Controls(aileron=aileron, elevator=elevator, rudder=rudder)
