"""Configuration of the MCAP recorder."""

from __future__ import annotations

from enum import Enum

from pydantic import Field

from pilsim.scenario.base import ConfigModel


class Compression(str, Enum):
    """Chunk compression of the MCAP file."""

    ZSTD = "zstd"
    LZ4 = "lz4"
    NONE = "none"


class RecordConfig(ConfigModel):
    """``[record]``: what goes into ``run.mcap`` and how."""

    compression: Compression = Field(Compression.ZSTD, description="Chunk compression: zstd, lz4 or none.")
    chunk_size_bytes: int = Field(
        262144, ge=1024, le=64 * 1024 * 1024,
        description="Uncompressed chunk size, bytes; a hard kill loses at most the open chunk.",
    )
    flush_interval_s: float = Field(
        1.0, gt=0.0,
        description="Simulated time between forced chunk flushes, s, so that a killed run keeps "
        "all but the last interval.",
    )
