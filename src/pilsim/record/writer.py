"""Write a run to MCAP: JSON-schema channels, log time = simulation time in integer ns."""

from __future__ import annotations

import json
from typing import IO, Any

import orjson
from mcap.writer import CompressionType, Writer

from pilsim.record.topics import ALL_TOPICS, Topic
from pilsim.scenario.record import Compression, RecordConfig

PROFILE = "pilsim"
_COMPRESSION = {
    Compression.ZSTD: CompressionType.ZSTD,
    Compression.LZ4: CompressionType.LZ4,
    Compression.NONE: CompressionType.NONE,
}


class McapRecorder:
    """Streams messages into an MCAP file the caller opened.

    The recorder never opens files (the runner owns the path). Chunks are flushed to the stream
    every ``flush_interval_s`` of simulated time, so a hard kill loses at most that interval;
    :meth:`finish` writes the summary and must run on every exit path (use it as a context
    manager).

    Parameters
    ----------
    stream : binary file object
        Where the file goes.
    config : RecordConfig
        Compression, chunk size and flush interval.
    library : str
        Name and version of the writing software, stored in the MCAP header.
    topics : tuple of Topic
        Channels to register.
    """

    def __init__(self, stream: IO[bytes], config: RecordConfig, *, library: str, topics: tuple[Topic, ...] = ALL_TOPICS) -> None:
        self._stream = stream
        self._writer = Writer(stream, chunk_size=config.chunk_size_bytes, compression=_COMPRESSION[config.compression])
        self._writer.start(profile=PROFILE, library=library)
        self._channels: dict[str, int] = {}
        for topic in topics:
            schema_id = self._writer.register_schema(
                name=topic.schema_name, encoding="jsonschema", data=json.dumps(topic.schema).encode()
            )
            self._channels[topic.name] = self._writer.register_channel(
                topic=topic.name, message_encoding="json", schema_id=schema_id
            )
        self._flush_interval_ns = int(round(config.flush_interval_s * 1e9))
        self._next_flush_ns = self._flush_interval_ns
        self._finished = False
        self.messages_written = 0

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        """Store a metadata record and push it to the stream at once."""
        self._writer.add_metadata(name=name, data=data)
        self._writer.flush()

    def write(self, topic: str, log_time_ns: int, message: dict[str, Any]) -> None:
        """Write one message; ``log_time_ns`` is simulation time.

        orjson encodes about 20x faster than the standard library on these messages (measured:
        0.8 vs 17 µs for a platform-state message), with the same shortest round-trip floats;
        NaN and infinities become null, so every message is valid JSON.
        """
        data = orjson.dumps(message, option=orjson.OPT_SERIALIZE_NUMPY)
        self._writer.add_message(
            channel_id=self._channels[topic], log_time=log_time_ns, data=data, publish_time=log_time_ns
        )
        self.messages_written += 1
        if log_time_ns >= self._next_flush_ns:
            self._writer.flush()
            self._next_flush_ns = log_time_ns + self._flush_interval_ns

    def finish(self) -> None:
        """Close the last chunk and write the summary (idempotent)."""
        if not self._finished:
            self._finished = True
            self._writer.finish()
            self._stream.flush()

    def __enter__(self) -> "McapRecorder":
        return self

    def __exit__(self, *exc: object) -> None:
        self.finish()
