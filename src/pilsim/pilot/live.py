"""Live joystick: MAVLink MANUAL_CONTROL over UDP, read without blocking once per frame."""

from __future__ import annotations

import time
from collections.abc import Callable

from pilsim.errors import SetupError
from pilsim.pilot.mapping import map_axis
from pilsim.scenario.pilot import Control, JoystickMessage, LivePilotConfig
from pilsim.signals import Controls

_INVALID_AXIS = 32767
_MAVLINK_TYPE = {JoystickMessage.MANUAL_CONTROL: "MANUAL_CONTROL", JoystickMessage.RC_CHANNELS: "RC_CHANNELS"}


class LiveMavlinkPilot:
    """Controls from a live MAVLink stream.

    Every frame drains what has arrived and keeps the latest stick position. Packets that do not
    parse are counted and ignored; after ``timeout_s`` of silence (wall clock) the controls fall
    back to neutral, and each such fallback is counted, so a stream that stops or garbles never
    stops the loop.

    Parameters
    ----------
    config : LivePilotConfig
    clock : callable
        Monotonic wall clock in s (injectable for tests).
    """

    def __init__(self, config: LivePilotConfig, *, clock: Callable[[], float] = time.monotonic) -> None:
        from pymavlink import mavutil

        self.config = config
        self._clock = clock
        self._mapping = config.resolved_mapping()
        self._wanted = _MAVLINK_TYPE[config.message]
        try:
            self._connection = mavutil.mavlink_connection(
                f"udpin:{config.host}:{config.port}", robust_parsing=True, source_system=255
            )
        except OSError as exc:
            raise SetupError("pilot.port", f"cannot listen on udp {config.host}:{config.port}: {exc.strerror or exc}") from None
        self._values = {c: 0.0 for c in self._mapping}
        self._last_rx: float | None = None
        self._fallback = True
        self.packets = 0
        self.fallbacks = 0

    @property
    def malformed(self) -> int:
        """Packets that failed to parse (bad CRC, truncated, garbage)."""
        return int(self._connection.mav.total_receive_errors)

    @property
    def connected(self) -> bool:
        """True while packets keep arriving within the timeout."""
        return not self._fallback

    def reset(self) -> None:
        """Forget the last stick position."""
        self._values = {c: 0.0 for c in self._mapping}
        self._last_rx = None
        self._fallback = True

    def step(self, time_s: float, frame: object = None) -> Controls:
        """Drain the socket and return the current controls (neutral after a silence)."""
        while True:
            try:
                message = self._connection.recv_msg()
            except Exception:  # noqa: BLE001 - a garbled datagram must never stop the loop
                message = None
                self._connection.mav.total_receive_errors += 1
            if message is None:
                break
            if message.get_type() != self._wanted:
                continue
            values = message.to_dict()
            for control, axis in self._mapping.items():
                raw = values.get(axis.field)
                if raw is None or raw == _INVALID_AXIS:
                    continue
                self._values[control] = float(map_axis(float(raw), axis))
            self.packets += 1
            self._last_rx = self._clock()
        silent = self._last_rx is None or self._clock() - self._last_rx > self.config.timeout_s
        if silent and not self._fallback:
            self.fallbacks += 1
        self._fallback = silent
        if silent:
            return Controls()
        return Controls(**{c.value: v for c, v in self._values.items()})

    def close(self) -> None:
        """Close the socket."""
        self._connection.close()
