"""Stages of the closed loop that wrap the pilot and the flight adapter."""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import numpy as np

from pilsim.errors import SimulationDiverged
from pilsim.flight import JSBSimFlight
from pilsim.record import topics
from pilsim.runner.frame import Frame
from pilsim.scenario.flight import EnvelopeConfig
from pilsim.units import FT_TO_M, KT_TO_MPS, RAD_TO_DEG


class PilotStage:
    """Asks the pilot for the controls of the frame."""

    name = "pilot"
    topics = ()

    def __init__(self, pilot: Any) -> None:
        self.pilot = pilot

    def step(self, frame: Frame) -> None:
        frame.controls = self.pilot.step(frame.time_s, frame)

    def messages(self, frame: Frame) -> Iterable[tuple[str, dict[str, Any]]]:
        return ()

    def metrics(self) -> dict[str, Any]:
        return {}

    def close(self) -> None:
        pass


class FlightStage:
    """Steps JSBSim and stops the run when the aircraft leaves its valid state.

    Parameters
    ----------
    flight : JSBSimFlight
        The trimmed aircraft.
    envelope : EnvelopeConfig
        Limits whose violation ends the run as diverged.
    """

    name = "flight"
    topics = (topics.AIRCRAFT_STATE, topics.CONTROLS)

    def __init__(self, flight: JSBSimFlight, envelope: EnvelopeConfig) -> None:
        self.flight = flight
        self._min_agl_m = envelope.min_altitude_agl_ft * FT_TO_M
        self._cas_range_mps = (
            envelope.min_calibrated_airspeed_kt * KT_TO_MPS,
            envelope.max_calibrated_airspeed_kt * KT_TO_MPS,
        )
        self._max_alpha_rad = math.radians(envelope.max_abs_alpha_deg)
        self._max_abs_bank_rad = 0.0

    def step(self, frame: Frame) -> None:
        motion = self.flight.step(frame.controls, frame.loads)
        frame.motion = motion
        self._check(motion)
        self._max_abs_bank_rad = max(self._max_abs_bank_rad, abs(float(motion.attitude_rad[0])))

    def _check(self, motion: Any) -> None:
        state = np.concatenate(
            (motion.attitude_rad, motion.velocity_body_mps, motion.omega_body_radps, motion.f_cg_body_mps2)
        )
        if not np.isfinite(state).all() or not math.isfinite(motion.altitude_m):
            raise SimulationDiverged("non_finite_state", f"aircraft state is not finite at t = {motion.time_s:.3f} s")
        if motion.altitude_agl_m < self._min_agl_m:
            raise SimulationDiverged("ground_impact", f"height above ground {motion.altitude_agl_m:.1f} m at t = {motion.time_s:.3f} s")
        cas = motion.calibrated_airspeed_mps
        if not self._cas_range_mps[0] <= cas <= self._cas_range_mps[1]:
            raise SimulationDiverged(
                "airspeed_envelope", f"calibrated airspeed {cas / KT_TO_MPS:.1f} kt at t = {motion.time_s:.3f} s"
            )
        if abs(motion.alpha_rad) > self._max_alpha_rad:
            raise SimulationDiverged(
                "alpha_envelope", f"angle of attack {motion.alpha_rad * RAD_TO_DEG:.1f} deg at t = {motion.time_s:.3f} s"
            )

    def messages(self, frame: Frame) -> Iterable[tuple[str, dict[str, Any]]]:
        yield topics.AIRCRAFT_STATE.name, topics.aircraft_state_message(frame.motion)
        yield topics.CONTROLS.name, topics.controls_message(frame.controls, self.flight.control_positions())

    def metrics(self) -> dict[str, Any]:
        return {"max_abs_bank_deg": self._max_abs_bank_rad * RAD_TO_DEG}

    def close(self) -> None:
        self.flight.close()
