"""Stages of the closed loop that wrap the pilot and the flight adapter."""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import numpy as np

from pilsim.errors import SimulationDiverged
from pilsim.flight import JSBSimFlight
from pilsim.pilot import LiveMavlinkPilot
from pilsim.record import topics
from pilsim.runner.frame import Frame
from pilsim.scenario.flight import EnvelopeConfig
from pilsim.units import FT_TO_M, KT_TO_MPS, RAD_TO_DEG


class PilotStage:
    """Asks the pilot for the controls of the frame (from what it saw in the last frame)."""

    name = "pilot"

    def __init__(self, pilot: Any) -> None:
        self.pilot = pilot
        self._live = isinstance(pilot, LiveMavlinkPilot)
        self.topics = (topics.LIVE_INPUT,) if self._live else ()

    def start(self, frame: Frame) -> None:
        pass

    def step(self, frame: Frame) -> None:
        frame.controls = self.pilot.step(frame.time_s, frame)

    def messages(self, frame: Frame) -> Iterable[tuple[str, dict[str, Any]]]:
        if self._live:
            yield topics.LIVE_INPUT.name, topics.live_input_message(self.pilot)

    def metrics(self) -> dict[str, Any]:
        figures: dict[str, Any] = {"kind": type(self.pilot).__name__}
        if self._live:
            figures.update(packets=self.pilot.packets, malformed=self.pilot.malformed, fallbacks=self.pilot.fallbacks)
        return figures

    def close(self) -> None:
        close = getattr(self.pilot, "close", None)
        if close is not None:
            close()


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

    def start(self, frame: Frame) -> None:
        frame.motion = self.flight.motion()

    def step(self, frame: Frame) -> None:
        motion = self.flight.step(frame.controls, frame.loads)
        frame.motion = motion
        self._check(motion)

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
        return {}  # the task figures come from the finished log (run_metrics)

    def close(self) -> None:
        self.flight.close()
