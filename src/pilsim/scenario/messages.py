"""One line per validation failure: ``key: problem``, with the key as the user wrote it."""

from __future__ import annotations

from typing import Any

from pydantic import ValidationError

__all__ = ["format_validation_error"]


def format_validation_error(exc: ValidationError, data: dict[str, Any]) -> str:
    """Turn the first error of a pydantic ``ValidationError`` into ``key: problem``.

    Union tags that pydantic puts in the location (``pilot.inputs[0].doublet.amplitude``) are
    dropped so that the key is the one the user wrote.
    """
    errors = exc.errors()
    # A NaN or inf given where a union also allows an integer fails both members; the member
    # that says why (not finite) is the one to report.
    error = next((e for e in errors if e["type"] == "finite_number"), errors[0])
    key = _dotted_key(error["loc"], data)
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


def _dotted_key(loc: tuple, data: Any) -> str:
    parts: list[str] = []
    node = data
    last = len(loc) - 1
    for index, item in enumerate(loc):
        if isinstance(item, int):
            parts.append(f"[{item}]")
            node = node[item] if isinstance(node, list) and item < len(node) else None
            continue
        if item == "[key]":
            continue  # pydantic marks a bad dict key this way; the key itself is already named
        if isinstance(node, dict) and item not in node and (index < last or item in node.values()):
            continue  # a union tag pydantic adds to the location, not a key the user wrote
        parts.append(("." if parts else "") + str(item))
        node = node.get(item) if isinstance(node, dict) else None
    return "".join(parts)

