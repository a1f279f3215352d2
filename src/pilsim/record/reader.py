"""Read a pilsim MCAP log back, including one left truncated by a killed run."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from mcap.records import Channel, Header, Message, Metadata
from mcap.stream_reader import StreamReader

from pilsim.record.writer import PROFILE


class LogError(ValueError):
    """The file is not a readable pilsim log (bad input, exit code 2)."""


@dataclass
class RunLog:
    """Everything read from a log.

    Attributes
    ----------
    metadata : dict
        Metadata records by name (each a dict of str to str).
    messages : dict
        Per topic, the list of ``(log_time_ns, message)`` in file order.
    truncated : bool
        True when the file ended before its footer (a killed run); what it holds is still here.
    """

    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    messages: dict[str, list[tuple[int, dict[str, Any]]]] = field(default_factory=dict)
    truncated: bool = False

    def series(self, topic: str, key: str) -> np.ndarray:
        """Stack field ``key`` (dots for nesting, e.g. ``"input.aileron"``) of every message of ``topic``."""
        if topic not in self.messages:
            raise LogError(f"log has no topic {topic!r}")
        parts = key.split(".")
        values = []
        for _, message in self.messages[topic]:
            value: Any = message
            for part in parts:
                value = value[part]
            values.append(value)
        return np.asarray(values, dtype=float)

    def times_s(self, topic: str) -> np.ndarray:
        """Log times of ``topic`` in s."""
        return np.array([t for t, _ in self.messages.get(topic, [])], dtype=np.int64) * 1e-9


def read_log(path: str | Path) -> RunLog:
    """Read a pilsim MCAP file.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    RunLog

    Raises
    ------
    LogError
        Missing file, not MCAP, or an MCAP file not written by pilsim.
    """
    path = Path(path)
    log = RunLog()
    channels: dict[int, str] = {}
    try:
        stream = path.open("rb")
    except OSError as exc:
        raise LogError(f"{path}: cannot open: {exc.strerror or exc}") from None
    with stream:
        reader = StreamReader(stream, validate_crcs=True)
        try:
            for record in reader.records:
                if isinstance(record, Header):
                    if record.profile != PROFILE:
                        raise LogError(f"{path}: MCAP file with profile {record.profile!r}, not a pilsim log")
                elif isinstance(record, Channel):
                    channels[record.id] = record.topic
                    log.messages.setdefault(record.topic, [])
                elif isinstance(record, Message):
                    topic = channels.get(record.channel_id)
                    if topic is not None:
                        log.messages[topic].append((record.log_time, json.loads(record.data)))
                elif isinstance(record, Metadata):
                    log.metadata[record.name] = dict(record.metadata)
        except LogError:
            raise
        except Exception as exc:  # noqa: BLE001
            # A killed writer leaves a partial record at the end (the decoder may fail in any of
            # its layers: framing, zstd, lz4, JSON); the complete chunks before it stand.
            if not channels and not log.metadata:
                raise LogError(f"{path}: not a readable MCAP file ({type(exc).__name__}: {exc})") from None
            log.truncated = True
    if not channels and not log.metadata:
        raise LogError(f"{path}: MCAP file holds no pilsim channels")
    return log
