"""Pilots: scripted inputs, the synthetic compensatory pilot, joystick-log replay, live MAVLink."""

from pilsim.pilot.live import LiveMavlinkPilot
from pilsim.pilot.replay import JoystickTrace, ReplayPilot, read_joystick_log
from pilsim.pilot.scripted import ScriptedPilot
from pilsim.pilot.synthetic import SyntheticPilot
from pilsim.pilot.task_metrics import bank_task_metrics

__all__ = [
    "JoystickTrace",
    "LiveMavlinkPilot",
    "ReplayPilot",
    "ScriptedPilot",
    "SyntheticPilot",
    "bank_task_metrics",
    "read_joystick_log",
]
