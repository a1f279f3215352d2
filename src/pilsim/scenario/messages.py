"""One line per validation failure: ``key: problem``, with the key as the user wrote it."""

from __future__ import annotations

import json
import re
import typing
from typing import Any

from pydantic import BaseModel, ValidationError

__all__ = ["format_validation_error", "key_part"]

_BARE = re.compile(r"[A-Za-z0-9_-]+")


def key_part(name: object) -> str:
    """One part of a dotted key as TOML writes it: bare, or quoted with escapes (so a key made of
    control characters cannot break the one-line message)."""
    text = str(name)
    return text if _BARE.fullmatch(text) else json.dumps(text)


def format_validation_error(exc: ValidationError, data: dict[str, Any], model: type[BaseModel] | None = None) -> str:
    """Turn the first error of a pydantic ``ValidationError`` into ``key: problem``.

    Union tags that pydantic puts in the location (``pilot.inputs[0].doublet.amplitude``) are
    dropped so that the key is the one the user wrote (reliably when ``model``, the validated
    model, is given).
    """
    errors = exc.errors()
    # A NaN or inf given where a union also allows an integer fails both members; the member
    # that says why (not finite) is the one to report.
    error = next((e for e in errors if e["type"] == "finite_number"), errors[0])
    key = _dotted_key(error["loc"], data, model)
    message = error["msg"]
    if message.startswith("Value error, "):
        message = message[len("Value error, "):]
    if error["type"] == "finite_number":
        message = f"must be finite (got {error['input']!r})"
    elif error["type"] == "extra_forbidden":
        message = "unknown key"
    elif error["type"] in ("union_tag_invalid", "union_tag_not_found"):
        field = error["ctx"]["discriminator"].strip("'")
        field = "kind" if field.endswith("()") else field
        key = f"{key}.{field}" if key else field
        if error["type"] == "union_tag_not_found":
            message = "required key is missing"
        else:
            message = f"unknown value {error['ctx']['tag']!r} (expected one of {error['ctx']['expected_tags']})"
    elif error["type"] == "missing":
        message = "required key is missing"
    elif "input" in error and error["type"] != "value_error":
        message = f"{message} (got {error['input']!r})"
    more = len(exc.errors()) - 1
    suffix = f" (and {more} more problem{'s' if more > 1 else ''})" if more else ""
    return f"{key or '<top level>'}: {message}{suffix}"


def _models_in(annotation: Any) -> tuple[type[BaseModel], ...]:
    """The configuration models a field's annotation can hold (through unions, tuples, dicts)."""
    found: list[type[BaseModel]] = []
    stack = [annotation]
    while stack:
        item = stack.pop()
        if isinstance(item, type) and issubclass(item, BaseModel):
            found.append(item)
        else:
            stack.extend(typing.get_args(item))
    return tuple(found)


def _dotted_key(loc: tuple, data: Any, model: type[BaseModel] | None) -> str:
    """The key of an error's location as the user wrote it.

    pydantic puts the tag of a union member into the location (``geometry.parametric``); with
    the model known, a location item that is neither a field nor a key of the data is such a tag.
    """
    parts: list[str] = []
    node = data
    candidates = (model,) if model is not None else ()
    last = len(loc) - 1
    for index, item in enumerate(loc):
        if isinstance(item, int):
            parts.append(f"[{item}]")
            node = node[item] if isinstance(node, list) and item < len(node) else None
            continue
        if item == "[key]":
            continue  # pydantic marks a bad dict key this way; the key itself is already named
        fields = [m.model_fields[item] for m in candidates if item in m.model_fields]
        written = isinstance(node, dict) and item in node
        if model is not None and not fields and not written:
            continue  # a union tag
        if model is None and isinstance(node, dict) and not written and (index < last or item in node.values()):
            continue  # a union tag, guessed without the model
        if fields:
            candidates = tuple(m for f in fields for m in _models_in(f.annotation))
        parts.append(("." if parts else "") + key_part(item))
        node = node.get(item) if isinstance(node, dict) else None
    return "".join(parts)
