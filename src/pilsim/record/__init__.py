"""MCAP logging: topic names and schemas (:mod:`.topics`), writer and reader."""

from pilsim.record.reader import LogError, RunLog, read_log
from pilsim.record.writer import McapRecorder

__all__ = ["LogError", "McapRecorder", "RunLog", "read_log"]
