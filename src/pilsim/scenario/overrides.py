"""Dotted-key overrides of a scenario's raw TOML tables (used by sweeps).

Overrides are applied to the parsed TOML data, before validation, so that a key the base file
leaves at its default, and keys with alternatives (``crossing_time_s`` or
``crossing_distance_m``), behave exactly as if the user had written them into the file.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from typing import Any


class OverrideError(ValueError):
    """A dotted key that cannot be set in the data (it runs through a value that is no table).

    Parameters
    ----------
    key : str
        The dotted key.
    problem : str
        What is wrong.
    """

    def __init__(self, key: str, problem: str) -> None:
        super().__init__(f"{key}: {problem}")
        self.key = key
        self.problem = problem


def set_dotted(data: dict[str, Any], key: str, value: Any) -> None:
    """Set ``data[a][b][c] = value`` for ``key = "a.b.c"``, creating missing tables in place.

    Raises
    ------
    OverrideError
        When a part of the key other than the last holds a value that is not a table.
    """
    parts = key.split(".")
    node = data
    for depth, part in enumerate(parts[:-1]):
        child = node.get(part)
        if child is None:
            child = node[part] = {}
        elif not isinstance(child, dict):
            prefix = ".".join(parts[: depth + 1])
            raise OverrideError(key, f"{prefix} is a value ({child!r}), not a table")
        node = child
    node[parts[-1]] = copy.deepcopy(value)


def get_dotted(data: Mapping[str, Any], key: str) -> Any:
    """The value at a dotted key (``KeyError`` when a part is missing)."""
    node: Any = data
    for part in key.split("."):
        if not isinstance(node, Mapping):
            raise KeyError(key)
        node = node[part]
    return node


def apply_overrides(data: Mapping[str, Any], overrides: Mapping[str, Any]) -> dict[str, Any]:
    """A deep copy of ``data`` with every dotted key of ``overrides`` set, in order.

    Parameters
    ----------
    data : mapping
        Parsed scenario TOML (left unchanged).
    overrides : mapping
        Dotted key -> value.

    Returns
    -------
    dict
    """
    out = copy.deepcopy(dict(data))
    for key, value in overrides.items():
        set_dotted(out, key, value)
    return out
