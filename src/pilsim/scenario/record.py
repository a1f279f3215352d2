"""Configuration of the MCAP recorder."""

from __future__ import annotations

from enum import StrEnum

from datetime import datetime

from pydantic import Field, field_validator

from pilsim.scenario.base import ConfigModel


class Compression(StrEnum):
    """Chunk compression of the MCAP file."""

    ZSTD = "zstd"
    LZ4 = "lz4"
    NONE = "none"


class RecordConfig(ConfigModel):
    """``[record]``: what goes into ``run.mcap`` and how."""

    chunk_size_bytes: int = Field(
        262144, ge=1024, le=64 * 1024 * 1024,
        description="Uncompressed chunk size, bytes; a hard kill loses at most the open chunk.",
    )
    # None by default: the frames are float64 state that lz4 shrinks by only ~18 % while it
    # costs 2.4x the writing time (4.1 against 9.9 us a frame for the default experiment).
    compression: Compression = Field(
        Compression.NONE, description="Chunk compression: none (default: the fastest), lz4 or zstd (smallest).")
    flush_interval_s: float = Field(
        1.0, gt=0.0, le=3600.0,
        description="Simulated time between forced chunk flushes, s, so that a killed run keeps "
        "all but the last interval.",
    )
    start_time_utc: str = Field(
        "2026-01-01T00:00:00Z",
        description="Wall-clock date of simulation time 0 in the log (ISO 8601, UTC), so viewers show a date; "
        "fixed by default, so that the same scenario and seed give the same bytes.",
    )

    @field_validator("start_time_utc")
    @classmethod
    def _iso(cls, value: str) -> str:
        try:
            parsed = datetime.fromisoformat(value.replace("Z", "+00:00"))
        except ValueError:
            raise ValueError(f"{value!r} is not an ISO 8601 date and time") from None
        if parsed.tzinfo is None:
            raise ValueError(f"{value!r} has no time zone (end it with Z for UTC)")
        return value

    @property
    def start_time_ns(self) -> int:
        """Log time of simulation time 0, ns since 1970 (UTC)."""
        parsed = datetime.fromisoformat(self.start_time_utc.replace("Z", "+00:00"))
        return int(parsed.timestamp()) * 1_000_000_000 + parsed.microsecond * 1000
