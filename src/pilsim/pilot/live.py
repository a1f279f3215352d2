"""Live joystick: MAVLink MANUAL_CONTROL over UDP, read without blocking once per frame."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import socket
import time
from collections.abc import Callable

from pilsim.fields import quantity
from pilsim.errors import SetupError
from pilsim.pilot.mapping import INVALID_AXIS, MAVLINK_TYPE, map_axis
from pilsim.scenario.pilot import LivePilotConfig
from pilsim.signals import Controls



@dataclass(frozen=True, slots=True)
class LiveInput:
    """State of the live joystick link in a frame: topic ``/pilot/live`` (at the frame's start)."""

    TOPIC: ClassVar[str] = "/pilot/live"
    AT_FRAME_END: ClassVar[bool] = False

    connected: float = quantity("1", "1 while packets arrive within the timeout, else 0", kind="int")
    packets: float = quantity("count", "Control packets received so far", kind="int")
    malformed: float = quantity("count", "Datagrams that failed to parse so far", kind="int")
    fallbacks: float = quantity("count", "Times the controls fell back to neutral", kind="int")

    @staticmethod
    def row_of(pilot: LiveMavlinkPilot) -> tuple[float, float, float, float]:
        """The row of a pilot's counters now."""
        return (1.0 if pilot.connected else 0.0, float(pilot.packets), float(pilot.malformed), float(pilot.fallbacks))


class LiveMavlinkPilot:
    """Controls from a live MAVLink stream over UDP.

    Every frame drains the datagrams that have arrived and keeps the latest stick position. Each
    datagram is parsed on its own (a fresh pymavlink parser per datagram), so a garbled datagram
    is counted and dropped without swallowing the good packet after it. After ``timeout_s`` of
    silence (wall clock) the controls fall back to neutral, and each such fallback is counted, so
    a stream that stops or garbles never stops the loop.

    Parameters
    ----------
    config : LivePilotConfig
    clock : callable
        Monotonic wall clock in s (injectable for tests).
    """

    def __init__(self, config: LivePilotConfig, *, clock: Callable[[], float] = time.monotonic) -> None:
        self.config = config
        self._clock = clock
        self._mapping = config.resolved_mapping()
        self._wanted = MAVLINK_TYPE[config.message]
        self._socket = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            self._socket.bind((config.host, config.port))
        except OSError as exc:
            self._socket.close()
            raise SetupError("pilot.port", f"cannot listen on udp {config.host}:{config.port}: {exc.strerror or exc}") from None
        self._socket.setblocking(False)
        self._values = {c: 0.0 for c in self._mapping}
        self._last_rx: float | None = None
        self._fallback = True
        self.packets = 0
        self.malformed = 0
        self.fallbacks = 0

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
                datagram = self._socket.recv(65535)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:
                self.malformed += 1
                break
            for message in self._parse(datagram):
                values = message.to_dict()
                for control, axis in self._mapping.items():
                    raw = values.get(axis.field)
                    if raw is None or raw == INVALID_AXIS:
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

    def _parse(self, datagram: bytes) -> list:
        # pymavlink's dialect module takes ~50 ms to import: only a live run pays for it.
        from pymavlink.dialects.v20 import common as mavlink

        parser = mavlink.MAVLink(None)
        parser.robust_parsing = True
        try:
            messages = parser.parse_buffer(datagram) or []
        except Exception:  # noqa: BLE001 - pymavlink raises several kinds on garbage
            self.malformed += 1
            return []
        good = [m for m in messages if m.get_type() == self._wanted]
        bad = sum(1 for m in messages if m.get_type() == "BAD_DATA")
        if bad or parser.buf_len() or not messages:
            self.malformed += 1
        return good

    def close(self) -> None:
        """Close the socket."""
        self._socket.close()
