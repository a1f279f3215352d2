"""What every ``pil`` command shares: exit codes, bad-input reporting, output folders, writes.

Bad input is one line on stderr, ``pil: error: FILE: key: problem``, and exit code 2, with nothing
written; a run that failed after it started is exit code 1 (its log is closed); Ctrl-C is 130.
Command modules import only click and this module at import time, so ``pil --help`` and
``pil --version`` stay fast; everything heavy is imported inside the command that needs it.
"""

from __future__ import annotations

import gc
import json
import os
from datetime import datetime
from pathlib import Path
from typing import Any

import click

from pilsim.files import atomic_write_text

__all__ = [
    "EXIT_BAD_INPUT",
    "EXIT_FAILED",
    "EXIT_INTERRUPTED",
    "EXIT_OK",
    "atomic_write_text",
    "bad_input",
    "collect_garbage",
    "default_out_dir",
    "prepare_out_dir",
    "write_json",
    "write_text",
]

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130


def bad_input(message: str) -> click.exceptions.Exit:
    """Print the one-line error and return the exit (``raise bad_input(...) from None``)."""
    click.echo(f"pil: error: {message}", err=True)
    return click.exceptions.Exit(EXIT_BAD_INPUT)


def collect_garbage() -> None:
    """Turn the cyclic garbage collector back on for a command that loops in Python for long.

    :func:`pilsim.cli.entry` starts with it off; what is alive now (modules, configuration,
    built blocks) lives until the end, so it is frozen out of the collector's passes. A no-op
    when the collector is on (``main`` called in-process, as the tests do).
    """
    if not gc.isenabled():
        gc.freeze()
        gc.enable()


def default_out_dir(prefix: str) -> Path:
    """``runs/<prefix>-<timestamp>/``: the default output folder of a command."""
    return Path("runs") / f"{prefix}-{datetime.now():%Y%m%d-%H%M%S}"


def prepare_out_dir(out: Path) -> Path:
    """Prove, before anything is computed, that the output folder can be written; create nothing.

    An existing folder gets a probe file (made and removed); a new one needs its nearest existing
    parent to be a writable folder. The folder itself is made by the first write, so bad input
    found later still leaves nothing behind.

    Raises
    ------
    click.exceptions.Exit
        Bad input (exit code 2) naming the folder.
    """
    try:
        if out.exists():
            if not out.is_dir():
                raise bad_input(f"{out}: cannot write output: not a folder")
            probe = out / ".pil-write-test"
            probe.write_bytes(b"")
            probe.unlink()
            return out
        parent = out.parent
        while not parent.exists():
            parent = parent.parent
        if not parent.is_dir() or not os.access(parent, os.W_OK | os.X_OK):
            raise bad_input(f"{out}: cannot write output: {parent} is not a writable folder")
    except OSError as exc:
        raise bad_input(f"{out}: cannot write output: {exc.strerror or exc}") from None
    return out


def write_text(path: Path, text: str) -> None:
    """Atomic write (its folder made if needed) whose failure is one line of bad input naming the file."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(path, text)
    except OSError as exc:
        raise bad_input(f"{path}: cannot write: {exc.strerror or exc}") from None


def write_json(path: Path, data: Any) -> None:
    """:func:`write_text` of strict JSON (no NaN)."""
    write_text(path, json.dumps(data, indent=2, allow_nan=False, ensure_ascii=False) + "\n")
