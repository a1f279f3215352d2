"""The run's log as the frame loop sees it: rows of the run's columns go in, MCAP comes out.

Two ways, the same bytes:

* :class:`InlineLog` encodes and writes in the calling thread (:class:`FramesWriter`);
* :class:`ForkedLog` hands the work to a child process forked when the run starts. The run's
  columns live in shared memory (:class:`~pilsim.runner.columns.Columns` with ``shared=True``),
  so a block is handed over as two numbers through a pipe, and the child encodes and writes it
  while the parent computes the next blocks. The log writer's calls hold the GIL; in another
  process they no longer compete with the frame loop's hand-overs. The child ignores Ctrl-C
  (the parent finishes the log after one) and finishes the log itself if the parent dies.

:func:`open_log` picks the forked log where it is safe (a POSIX fork, a real file, no other
threads yet) and the inline one otherwise (an in-memory stream, other platforms).
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import traceback
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import IO, Any, Protocol

from pilsim.record.frames_writer import FramesWriter
from pilsim.runner.columns import Columns
from pilsim.scenario.record import RecordConfig

__all__ = ["DerivedTopics", "ForkedLog", "InlineLog", "can_fork", "open_log"]


class DerivedTopics(Protocol):
    """Topics of JSON messages made from a block's rows as it is logged (the 3D scene)."""

    def channels(self) -> Mapping[str, tuple[str, dict]]:
        """``{topic: (schema name, JSON schema)}``."""

    def messages(self, columns: Columns, first: int, n: int) -> Iterable[tuple[str, Any, Sequence[bytes]]]:
        """``(topic, simulation times in ns, payloads)`` of frames ``first .. first + n``."""


def _blocks(columns: Columns, records: Sequence[type], first: int, n: int) -> list:
    return [(r, columns.times_ns(r, first, first + n), columns.arrays[r][first:first + n]) for r in records]


def _new_writer(stream: IO[bytes], config: RecordConfig, records: Sequence[type], start_time_ns: int,
                derived: DerivedTopics | None) -> FramesWriter:
    return FramesWriter(stream, config, records=records, start_time_ns=start_time_ns,
                        json_channels=derived.channels() if derived is not None else None)


def _write(writer: FramesWriter, columns: Columns, records: Sequence[type], derived: DerivedTopics | None,
           first: int, n: int) -> None:
    writer.write_block(_blocks(columns, records, first, n))
    if derived is not None:
        for topic, times_ns, payloads in derived.messages(columns, first, n):
            writer.write_payloads(topic, times_ns, payloads)


class InlineLog:
    """Write blocks in this thread."""

    def __init__(self, writer: FramesWriter, columns: Columns, records: Sequence[type],
                 derived: DerivedTopics | None = None) -> None:
        self._writer, self._columns, self._records = writer, columns, tuple(records)
        self._derived = derived

    def write(self, first: int, n: int) -> None:
        """Encode and write frames ``first .. first + n``."""
        _write(self._writer, self._columns, self._records, self._derived, first, n)

    def flush(self) -> None:
        """Push the open chunk to the file."""
        self._writer.flush()

    def finish(self) -> None:
        """Write the summary (idempotent)."""
        self._writer.finish()


class ForkedLog:
    """Write blocks in a forked child process (module docstring).

    Parameters
    ----------
    stream : binary file
        The open log file (the child writes through its descriptor; the parent writes nothing).
    config : RecordConfig
    records : sequence of type
    start_time_ns : int
    metadata : callable
        Returns the metadata records written after the header (name -> dict of str); called
        where the writer opens, so a forked log gathers them in the child.
    columns : Columns
        The run's columns, in shared memory.
    derived : DerivedTopics, optional
        Topics made from each block's rows (in the child).
    """

    def __init__(self, stream: IO[bytes], config: RecordConfig, records: Sequence[type], start_time_ns: int,
                 metadata: Callable[[], dict[str, dict[str, str]]], columns: Columns,
                 derived: DerivedTopics | None = None) -> None:
        stream.flush()
        read_cmd, write_cmd = os.pipe()
        read_ack, write_ack = os.pipe()
        pid = os.fork()
        if pid == 0:  # the child: write the log, never return into the parent's code
            code = 1
            try:
                os.close(write_cmd)
                os.close(read_ack)
                signal.signal(signal.SIGINT, signal.SIG_IGN)
                code = _serve(os.dup(stream.fileno()), read_cmd, write_ack, config, records, start_time_ns, metadata,
                              columns, derived)
            except BaseException:  # noqa: BLE001 - reported through the pipe or stderr, then exit
                traceback.print_exc()
            finally:
                os._exit(code)
        os.close(read_cmd)
        os.close(write_ack)
        self._pid = pid
        self._commands = os.fdopen(write_cmd, "wb", buffering=0)
        self._acks = os.fdopen(read_ack, "rb", buffering=0)
        self._open = True

    def _send(self, text: str) -> None:
        try:
            self._commands.write(text.encode() + b"\n")
        except BrokenPipeError:
            raise RuntimeError(f"the log process stopped: {self._reason()}") from None

    def _reason(self) -> str:
        message = self._acks.read().decode(errors="replace").strip()
        return message or "no message"

    def write(self, first: int, n: int) -> None:
        """Have the child write frames ``first .. first + n`` (their rows are final)."""
        self._send(f"w {first} {n}")

    def flush(self) -> None:
        """Have the child push its open chunk to the file."""
        self._send("f")

    def finish(self) -> None:
        """Write the rest and the summary, and wait for the child (idempotent); raise if it failed."""
        if not self._open:
            return
        self._open = False
        try:
            self._send("x")
        finally:
            self._commands.close()
            reply = self._acks.read().decode(errors="replace").strip()
            self._acks.close()
            _, status = os.waitpid(self._pid, 0)
        if status != 0 or reply != "ok":
            raise RuntimeError(f"the log process failed: {reply or f'exit status {status}'}")


def _serve(fd: int, commands: int, acks: int, config: RecordConfig, records: Sequence[type], start_time_ns: int,
           metadata: Callable[[], dict[str, dict[str, str]]], columns: Columns, derived: DerivedTopics | None) -> int:
    """The child's loop: one command per line; on end of input (the parent died) finish too."""
    ack = os.fdopen(acks, "wb", buffering=0)
    try:
        # Closing the file is inside: on a full disk its last flush fails too, and that is
        # reported like any other failure, not printed.
        with os.fdopen(fd, "wb") as stream, os.fdopen(commands, "rb") as lines:
            writer = _new_writer(stream, config, records, start_time_ns, derived)
            for name, data in metadata().items():
                writer.add_metadata(name, data)
            for line in lines:
                kind, *numbers = line.split()
                if kind == b"w":
                    first, n = int(numbers[0]), int(numbers[1])
                    _write(writer, columns, records, derived, first, n)
                elif kind == b"f":
                    writer.flush()
                elif kind == b"x":
                    break
            writer.finish()
    except BaseException as exc:  # noqa: BLE001 - the parent reports it
        ack.write(f"{type(exc).__name__}: {exc}".encode())
        ack.close()
        return 1
    ack.write(b"ok")
    ack.close()
    return 0


def can_fork(stream: Any) -> bool:
    """Whether :class:`ForkedLog` is safe here: POSIX fork, a file with a descriptor, one thread."""
    if not hasattr(os, "fork") or sys.platform == "darwin":  # macOS frameworks are not fork-safe
        return False
    try:
        stream.fileno()
    except (AttributeError, OSError, ValueError):
        return False
    # Forking a process with other threads (a live view's server, an SDL joystick) can copy a
    # lock some thread holds; then the child would hang.
    return threading.active_count() == 1


def open_log(stream: IO[bytes], config: RecordConfig, records: Sequence[type], start_time_ns: int,
             metadata: Callable[[], dict[str, dict[str, str]]], columns: Columns, *,
             forked: bool, derived: DerivedTopics | None = None) -> InlineLog | ForkedLog:
    """The run's log: forked when asked for and :func:`can_fork`, else inline (``metadata``
    and ``derived`` as for :class:`ForkedLog`)."""
    if forked and can_fork(stream):
        return ForkedLog(stream, config, records, start_time_ns, metadata, columns, derived)
    writer = _new_writer(stream, config, records, start_time_ns, derived)
    for name, data in metadata().items():
        writer.add_metadata(name, data)
    return InlineLog(writer, columns, records, derived)
