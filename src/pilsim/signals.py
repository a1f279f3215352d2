"""Signals that pass between the blocks of one frame (DESIGN.md, "One frame of the closed loop").

Each is a frozen dataclass of SI quantities whose names carry their unit and frame. Vectors are
float64 numpy arrays of shape (3,) or (6,).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, slots=True)
class AircraftMotion:
    """Aircraft motion of one frame, SI units, body axes (x forward, y right, z down).

    Attributes
    ----------
    time_s : float
        Simulation time.
    position_ned_m : ndarray, shape (3,)
        Position of the CG relative to the initial point, north/east/down.
    altitude_m : float
        Altitude above sea level.
    altitude_agl_m : float
        Height above ground level.
    attitude_rad : ndarray, shape (3,)
        Euler angles (phi, theta, psi).
    velocity_body_mps : ndarray, shape (3,)
        Velocity relative to the earth in body axes (u, v, w).
    calibrated_airspeed_mps : float
        Calibrated airspeed.
    alpha_rad, beta_rad : float
        Angle of attack and sideslip.
    f_cg_body_mps2 : ndarray, shape (3,)
        Specific force at the CG (f = a - g); about (0, 0, -9.81) in level flight.
    omega_body_radps : ndarray, shape (3,)
        Body rates (p, q, r).
    omega_dot_body_radps2 : ndarray, shape (3,)
        Body angular accelerations.
    r_pilot_body_m : ndarray, shape (3,)
        Lever arm from the CG to the pilot's eyepoint, body axes.
    f_pilot_ref_body_mps2 : ndarray, shape (3,)
        JSBSim's own specific force at the eyepoint (``accelerations/a-pilot-*``), a reference
        channel for the cockpit specific force of paper Eq. 1.
    """

    time_s: float
    position_ned_m: np.ndarray
    altitude_m: float
    altitude_agl_m: float
    attitude_rad: np.ndarray
    velocity_body_mps: np.ndarray
    calibrated_airspeed_mps: float
    alpha_rad: float
    beta_rad: float
    f_cg_body_mps2: np.ndarray
    omega_body_radps: np.ndarray
    omega_dot_body_radps2: np.ndarray
    r_pilot_body_m: np.ndarray
    f_pilot_ref_body_mps2: np.ndarray


@dataclass(frozen=True, slots=True)
class Controls:
    """Pilot control inputs, normalised, added to the trimmed control positions.

    Attributes
    ----------
    aileron, elevator, rudder : float
        Deflection commands in -1..1 with JSBSim's signs (positive aileron rolls right,
        positive elevator pitches nose down, positive rudder yaws left); the sum with the trim
        value is clipped to -1..1.
    throttle : float
        Throttle change; the sum with the trimmed throttle is clipped to 0..1.
    """

    aileron: float = 0.0
    elevator: float = 0.0
    rudder: float = 0.0
    throttle: float = 0.0


@dataclass(frozen=True, slots=True)
class ExternalLoads:
    """Disturbance loads on the aircraft, body axes, about the CG.

    Attributes
    ----------
    force_body_n : ndarray, shape (3,)
        Force in N.
    moment_body_nm : ndarray, shape (3,)
        Moment (rolling, pitching, yawing) in N m.
    wind_ned_mps : ndarray, shape (3,)
        Additional uniform wind (north, east, down) in m/s, set as JSBSim gust velocity.
    """

    force_body_n: np.ndarray
    moment_body_nm: np.ndarray
    wind_ned_mps: np.ndarray


@dataclass(frozen=True, slots=True)
class PlatformCommand:
    """Commanded platform motion in the platform inertial frame (DESIGN.md, Conventions).

    Attributes
    ----------
    pose : ndarray, shape (6,)
        (x, y, z) in m and Euler angles (phi, theta, psi) in rad of the moving frame.
    velocity : ndarray, shape (6,)
        Time derivative of ``pose`` (m/s and Euler-angle rates in rad/s).
    acceleration : ndarray, shape (6,)
        Second time derivative of ``pose`` (m/s^2 and rad/s^2).
    """

    pose: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray


def neutral_command() -> PlatformCommand:
    """Return the command that holds the platform at its neutral pose."""
    zero = np.zeros(6)
    return PlatformCommand(pose=zero.copy(), velocity=zero.copy(), acceleration=zero.copy())
