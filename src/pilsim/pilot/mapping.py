"""Joystick axis mapping: raw stick values to normalised control inputs."""

from __future__ import annotations

import numpy as np

from pilsim.scenario.pilot import AxisMapping, JoystickMessage

INVALID_AXIS = 32767
"""MANUAL_CONTROL marks an axis it does not send with INT16_MAX."""

MAVLINK_TYPE = {JoystickMessage.MANUAL_CONTROL: "MANUAL_CONTROL", JoystickMessage.RC_CHANNELS: "RC_CHANNELS"}
"""MAVLink message name of each joystick message kind."""


def map_axis(raw: np.ndarray | float, mapping: AxisMapping) -> np.ndarray:
    """Apply centre, range, deadband, sign and clipping to raw stick values.

    Parameters
    ----------
    raw : float or ndarray
        Raw values (MANUAL_CONTROL units, PWM microseconds, CSV units).
    mapping : AxisMapping

    Returns
    -------
    ndarray
        Normalised inputs in -1..1.
    """
    x = (np.asarray(raw, dtype=float) - mapping.center) / mapping.half_range
    if mapping.deadband > 0.0:
        magnitude = np.maximum(np.abs(x) - mapping.deadband, 0.0) / (1.0 - mapping.deadband)
        x = np.sign(x) * magnitude
    return np.clip(mapping.sign * x, -1.0, 1.0)
