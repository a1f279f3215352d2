"""The ``[pilot]`` table's kinds in one discriminated union.

Apart from :mod:`pilsim.scenario.pilot` because the joystick's table
(:mod:`pilsim.scenario.joystick`) builds on that module's :class:`~pilsim.scenario.pilot.Control`.
"""

from __future__ import annotations

from typing import Annotated, Union

from pydantic import Discriminator, Tag

from pilsim.scenario.joystick import JoystickPilotConfig
from pilsim.scenario.pilot import LivePilotConfig, ReplayPilotConfig, ScriptedPilotConfig, SyntheticPilotConfig

__all__ = ["HUMAN_PILOT_KINDS", "PilotConfig"]

HUMAN_PILOT_KINDS = frozenset({"live", "joystick"})
"""Pilots whose input comes from a person at run time: the loop takes it frame by frame."""


def _pilot_kind(value: object) -> str:
    # ``kind`` may be omitted: a pilot table without it is scripted.
    if isinstance(value, dict):
        return value.get("kind", "scripted")
    return getattr(value, "kind", "scripted")


PilotConfig = Annotated[
    Union[
        Annotated[ScriptedPilotConfig, Tag("scripted")],
        Annotated[SyntheticPilotConfig, Tag("synthetic")],
        Annotated[ReplayPilotConfig, Tag("replay")],
        Annotated[LivePilotConfig, Tag("live")],
        Annotated[JoystickPilotConfig, Tag("joystick")],
    ],
    Discriminator(_pilot_kind),
]
