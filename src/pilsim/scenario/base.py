"""Common base of every configuration model (bad input raises :class:`pilsim.errors.ConfigError`).

Configuration is parsed once, from TOML, into frozen pydantic models. Validation runs in pydantic's
strict JSON mode so that a TOML string never silently becomes a number, while TOML arrays still
fill tuple fields. Unknown keys are errors everywhere (``extra="forbid"``), and so are NaN and
infinite numbers in every float key (``allow_inf_nan=False``: the message says "must be finite"),
so that no range check ever compares against NaN and no block is ever built from an infinity.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import AfterValidator, BaseModel, ConfigDict, Field

from pilsim.errors import ConfigError

__all__ = ["ConfigError", "ConfigModel", "FolderName"]

_NOT_IN_NAMES = frozenset('/\\:*?"<>|')


def _one_folder_name(value: str) -> str:
    # Names become folder names (runs/<name>-<time>/, aircraft/<name>/): a separator, "..", or a
    # character some file systems refuse would put the output elsewhere or make it unwritable.
    if value in (".", "..") or any(c in _NOT_IN_NAMES or ord(c) < 32 for c in value):
        raise ValueError(f"must be a single folder name, without / \\ : * ? \" < > |, control "
                         f"characters, or . and .. (got {value!r})")
    return value


FolderName = Annotated[str, Field(min_length=1, max_length=100), AfterValidator(_one_folder_name)]
"""A name that becomes one folder name: a run's, a batch's, an aircraft's."""


class ConfigModel(BaseModel):
    """Frozen, strict, closed configuration model (the base of every ``[table]``).

    Validators are built when a model first validates (``defer_build``), not when its class is
    made: a scenario then builds one schema for its whole tree, about 0.1 s less at every start
    than a schema per model class, most of which a command never uses.
    """

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, validate_default=True, allow_inf_nan=False,
                              defer_build=True)
