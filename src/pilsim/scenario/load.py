"""Read a scenario TOML file into a :class:`~pilsim.scenario.model.Scenario`.

This is the only place that parses scenario files. Every problem becomes one
:class:`~pilsim.scenario.base.ConfigError` line: ``FILE: KEY: PROBLEM``.
"""

from __future__ import annotations

import json
import tomllib
from pathlib import Path
from typing import Any, TypeVar

from pydantic import BaseModel, ValidationError

from pilsim.errors import ConfigError
from pilsim.scenario.messages import format_validation_error
from pilsim.scenario.model import Scenario
from pilsim.scenario.tree import MAX_DEPTH, bracket_overflow_key, find_problem

ModelT = TypeVar("ModelT", bound=BaseModel)


def read_toml(path: Path) -> dict[str, Any]:
    """Read a TOML file, turning every failure into a :class:`ConfigError`.

    Parameters
    ----------
    path : Path
        The file.

    Returns
    -------
    dict
        The parsed tables.
    """
    try:
        text = path.read_bytes().decode("utf-8")
    except FileNotFoundError:
        raise ConfigError(f"{path}: file not found") from None
    except IsADirectoryError:
        raise ConfigError(f"{path}: is a directory, expected a TOML file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: cannot read: {exc}") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: TOML syntax error: {exc}") from None
    except RecursionError:
        # tomllib parses arrays and inline tables recursively: hundreds of levels exhaust the stack.
        key = bracket_overflow_key(text)
        where = f"{key}: " if key else ""
        raise ConfigError(f"{path}: {where}arrays or inline tables nested deeper than {MAX_DEPTH} levels") from None


def validate_model(model: type[ModelT], data: dict[str, Any], *, source: str) -> ModelT:
    """Validate parsed data against a configuration model.

    Parameters
    ----------
    model : type
        The pydantic model class.
    data : dict
        Parsed TOML tables.
    source : str
        File name used in error messages.

    Returns
    -------
    model instance
    """
    problem = find_problem(data)
    if problem is not None:
        raise ConfigError(f"{source}: {problem}")
    payload = json.dumps(data)
    try:
        return model.model_validate_json(payload)
    except ValidationError as exc:
        raise ConfigError(f"{source}: {format_validation_error(exc, data, model)}") from None


def load_scenario(path: str | Path) -> Scenario:
    """Parse and validate a scenario file.

    Parameters
    ----------
    path : str or Path
        The TOML file. Its stem is the default scenario name.

    Returns
    -------
    Scenario
        The frozen, fully resolved scenario.

    Raises
    ------
    ConfigError
        On any bad input, with one line naming the file, key and problem.
    """
    path = Path(path)
    data = read_toml(path)
    data.setdefault("name", path.stem)
    return validate_model(Scenario, data, source=str(path))
