"""Common base of every configuration model (bad input raises :class:`pilsim.errors.ConfigError`).

Configuration is parsed once, from TOML, into frozen pydantic models. Validation runs in pydantic's
strict JSON mode so that a TOML string never silently becomes a number, while TOML arrays still
fill tuple fields. Unknown keys are errors everywhere (``extra="forbid"``).
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict

from pilsim.errors import ConfigError

__all__ = ["ConfigError", "ConfigModel"]


class ConfigModel(BaseModel):
    """Frozen, strict, closed configuration model (the base of every ``[table]``).

    Validators are built when a model first validates (``defer_build``), not when its class is
    made: a scenario then builds one schema for its whole tree, about 0.1 s less at every start
    than a schema per model class, most of which a command never uses.
    """

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, validate_default=True, defer_build=True)
