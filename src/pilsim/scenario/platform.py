"""The ``[platform]`` table: hexapod geometry, limits, safety logic, dynamics and sensors.

TOML keys carry their unit (``roll``… in ``angular_excursion_deg``, ``command_delay_ms``); the
properties of each model give SI values for use inside. Defaults reproduce the reference paper
(Fucke & Luckner): TABLE 1 limits, τ1 = 34 ms, τ2 = 67 ms, a 30 Hz seat accelerometer, and a
drive-logic resonance near 0.9 Hz (FIG 11). The default geometry is sized so that every single-axis
TABLE 1 excursion is reachable within the actuator strokes (see :mod:`pilsim.platform.sizing`).

Geometry is given either by parameters (``[platform.geometry]`` with radii, pair separations and
neutral height) or by explicit joint coordinates (``base_joints_m`` and ``upper_joints_m``); the
presence of ``base_joints_m``/``upper_joints_m`` selects the second form, and parameters of the
other form are then rejected as unknown keys. Either way
:meth:`PlatformConfig.joint_coordinates_m` returns the resolved joints and
:meth:`PlatformConfig.joint_coordinates_json` a JSON-able dict for the log metadata.

Example
-------
.. code-block:: toml

    [platform.geometry]
    base_radius_m = 1.8
    neutral_height_m = 2.8

    [platform.limits]
    angular_excursion_deg = [28.0, 34.0, 37.0]

    [platform.dynamics]
    command_delay_ms = 34.0
    servo_mode = "dof"
"""

from __future__ import annotations

import math
from enum import StrEnum
from typing import Annotated, Any

import numpy as np
from pydantic import Discriminator, Field, Tag, model_validator

from pilsim.scenario.base import ConfigModel
from pilsim.scenario.platform_joints import coincident_joint_pairs, joints_from_parameters, neutral_leg_lengths_m
from pilsim.units import DEG_TO_RAD, G0_MPS2

class ServoMode(StrEnum):
    """Where the second-order servo acts."""

    DOF = "dof"
    """One servo per pose DOF (default; the describing functions of paper FIG 11 are per DOF)."""
    ACTUATOR = "actuator"
    """One servo per leg; leg accelerations are mapped to pose accelerations by the Jacobian."""


# Ranges wide enough for any motion system, narrow enough that no product of them overflows
# and no joint layout collapses onto a point: the key at fault is then the one named.
Length = Annotated[float, Field(ge=1e-3, le=100.0)]
"""A size of the hexapod (radius, height, leg length), m."""
Coordinate = Annotated[float, Field(ge=-100.0, le=100.0)]
"""A joint or sensor coordinate, m."""
Positive = Annotated[float, Field(ge=1e-6, le=1e6)]
"""A positive limit or rate (units of the key)."""
AngleLimitDeg = Annotated[float, Field(ge=1e-3, lt=90.0)]
Fraction = Annotated[float, Field(gt=0.0, lt=1.0)]
Vec3 = tuple[Coordinate, Coordinate, Coordinate]
Joints = Annotated[tuple[Vec3, ...], Field(min_length=6, max_length=6)]
Positive3 = tuple[Positive, Positive, Positive]
NaturalFrequency6 = tuple[(Annotated[float, Field(ge=1e-3, le=1000.0)],) * 6]
Damping6 = tuple[(Annotated[float, Field(ge=1e-3, le=100.0)],) * 6]
FeedForward = Annotated[float, Field(ge=0.0, le=5.0)]
Fraction6 = tuple[FeedForward, FeedForward, FeedForward, FeedForward, FeedForward, FeedForward]


class _StrokeConfig(ConfigModel):
    """Actuator stroke, shared by both geometry forms."""

    leg_min_length_m: Length = Field(
        default=2.20, description="Joint-to-joint length of a fully retracted actuator, m."
    )
    leg_max_length_m: Length = Field(
        default=3.95, description="Joint-to-joint length of a fully extended actuator, m."
    )

    def joint_coordinates_m(self) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover - abstract
        raise NotImplementedError

    def _check(self, joints_field: str) -> None:
        """Raise ``ValueError`` naming the offending field for a stroke the neutral pose is not in.

        Whether the layout can serve as a motion system at all (a singular Jacobian) is the
        platform model's to judge, when it is built (:meth:`pilsim.platform.geometry
        .HexapodGeometry.from_config`; ``pil validate`` builds it).
        """
        if self.leg_min_length_m >= self.leg_max_length_m:
            raise ValueError(
                f"leg_max_length_m = {self.leg_max_length_m} m must exceed "
                f"leg_min_length_m = {self.leg_min_length_m} m"
            )
        l0 = neutral_leg_lengths_m(*self.joint_coordinates_m())
        if l0.min() <= self.leg_min_length_m or l0.max() >= self.leg_max_length_m:
            raise ValueError(
                f"{joints_field}: the neutral pose (leg lengths {l0.min():.4f}..{l0.max():.4f} m) "
                f"is outside the stroke [leg_min_length_m, leg_max_length_m] = "
                f"[{self.leg_min_length_m}, {self.leg_max_length_m}] m"
            )


class ParametricGeometryConfig(_StrokeConfig):
    """Hexapod given by radii, pair separations and neutral height (layout in
    :mod:`pilsim.scenario.platform_joints`).

    Defaults (sized in :mod:`pilsim.platform.sizing`): base radius 1.80 m, upper radius 1.00 m,
    20° pair separations, neutral height 2.80 m, legs 2.20–3.95 m (1.75 m stroke).
    """

    base_radius_m: Length = Field(default=1.80, description="Radius of the base joint circle, m.")
    upper_radius_m: Length = Field(
        default=1.00, description="Radius of the upper (moving) joint circle, m."
    )
    base_pair_separation_deg: float = Field(
        default=20.0,
        ge=0.0,
        lt=120.0,
        description="Angle between the two joints of a base pair, deg.",
    )
    upper_pair_separation_deg: float = Field(
        default=20.0,
        ge=0.0,
        lt=120.0,
        description="Angle between the two joints of an upper pair, deg.",
    )
    neutral_height_m: Length = Field(
        default=2.80,
        description="Height of the upper above the base joint plane in the neutral pose, m.",
    )

    def joint_coordinates_m(self) -> tuple[np.ndarray, np.ndarray]:
        """Base joints (6, 3), inertial frame, and upper joints (6, 3), moving frame, m."""
        return joints_from_parameters(
            base_radius_m=self.base_radius_m,
            upper_radius_m=self.upper_radius_m,
            base_pair_separation_rad=self.base_pair_separation_deg * DEG_TO_RAD,
            upper_pair_separation_rad=self.upper_pair_separation_deg * DEG_TO_RAD,
            neutral_height_m=self.neutral_height_m,
        )

    @model_validator(mode="after")
    def _valid_layout(self) -> ParametricGeometryConfig:
        base, upper = self.joint_coordinates_m()
        if coincident_joint_pairs(base):
            raise ValueError(
                f"base_pair_separation_deg = {self.base_pair_separation_deg} puts two base joints "
                "at the same point"
            )
        if coincident_joint_pairs(upper):
            raise ValueError(
                f"upper_pair_separation_deg = {self.upper_pair_separation_deg} puts two upper "
                "joints at the same point"
            )
        self._check("neutral_height_m")
        return self


class JointGeometryConfig(_StrokeConfig):
    """Hexapod given by explicit joint coordinates (frames of DESIGN.md)."""

    base_joints_m: Joints = Field(
        description="Six base joints B_i, inertial frame (x fwd, y right, z down; z > 0), m."
    )
    upper_joints_m: Joints = Field(
        description="Six upper joints P_i (leg i joins B_i to P_i), moving frame, centroid 0, m."
    )

    def joint_coordinates_m(self) -> tuple[np.ndarray, np.ndarray]:
        """Base joints (6, 3), inertial frame, and upper joints (6, 3), moving frame, m."""
        return np.array(self.base_joints_m, dtype=float), np.array(self.upper_joints_m, dtype=float)

    @model_validator(mode="after")
    def _valid_joints(self) -> JointGeometryConfig:
        base, upper = self.joint_coordinates_m()
        for name, joints in (("base_joints_m", base), ("upper_joints_m", upper)):
            pairs = coincident_joint_pairs(joints)
            if pairs:
                raise ValueError(f"{name}: joints {pairs} coincide")
        if np.any(base[:, 2] <= 0.0):
            raise ValueError("base_joints_m: z must be positive (base below the platform, z down)")
        centroid = upper.mean(axis=0)
        if np.any(np.abs(centroid) > 1e-6):
            raise ValueError(
                f"upper_joints_m: centroid {centroid.round(6).tolist()} must be the origin "
                "(the moving frame is centred on the upper joints)"
            )
        self._check("base_joints_m")
        return self


def _geometry_form(value: Any) -> str:
    if isinstance(value, dict):
        return "joints" if ("base_joints_m" in value or "upper_joints_m" in value) else "parametric"
    return "joints" if isinstance(value, JointGeometryConfig) else "parametric"


GeometryConfig = Annotated[
    Annotated[ParametricGeometryConfig, Tag("parametric")]
    | Annotated[JointGeometryConfig, Tag("joints")],
    Discriminator(_geometry_form),
]


class LimitsConfig(ConfigModel):
    """Per-DOF limits (paper TABLE 1) and actuator limits.

    Actuator defaults: every single-axis TABLE 1 velocity and acceleration, anywhere on its
    excursion, needs at most 0.57 m/s and 9.3 m/s² of a leg of the default geometry; the limits
    below leave about 20 % headroom, so single-axis motion is bounded by TABLE 1 and combined
    motion by the actuators.
    """

    linear_excursion_m: Positive3 = Field(
        default=(1.4, 1.2, 0.9), description="Surge, sway, heave excursion limits (±), m."
    )
    angular_excursion_deg: tuple[AngleLimitDeg, AngleLimitDeg, AngleLimitDeg] = Field(
        default=(28.0, 34.0, 37.0), description="Roll, pitch, yaw excursion limits (±), deg."
    )
    linear_velocity_mps: Positive3 = Field(
        default=(0.7, 0.7, 0.6), description="Surge, sway, heave velocity limits (±), m/s."
    )
    angular_velocity_degps: Positive3 = Field(
        default=(25.0, 25.0, 25.0), description="Roll, pitch, yaw Euler-rate limits (±), deg/s."
    )
    linear_acceleration_g: Positive3 = Field(
        default=(0.8, 0.8, 1.0), description="Surge, sway, heave acceleration limits (±), g."
    )
    angular_acceleration_degps2: Positive3 = Field(
        default=(250.0, 250.0, 250.0),
        description="Roll, pitch, yaw acceleration limits (±), deg/s².",
    )
    actuator_velocity_mps: Positive = Field(
        default=0.7, description="Largest leg extension/retraction rate, m/s."
    )
    actuator_acceleration_mps2: Positive = Field(
        default=12.0, description="Largest leg acceleration, m/s²."
    )

    @property
    def excursion(self) -> tuple[float, ...]:
        """Excursion limits (m, m, m, rad, rad, rad)."""
        return self.linear_excursion_m + tuple(a * DEG_TO_RAD for a in self.angular_excursion_deg)

    @property
    def velocity(self) -> tuple[float, ...]:
        """Velocity limits (m/s, rad/s)."""
        return self.linear_velocity_mps + tuple(a * DEG_TO_RAD for a in self.angular_velocity_degps)

    @property
    def acceleration(self) -> tuple[float, ...]:
        """Acceleration limits (m/s², rad/s²)."""
        return tuple(a * G0_MPS2 for a in self.linear_acceleration_g) + tuple(
            a * DEG_TO_RAD for a in self.angular_acceleration_degps2
        )


class SafetyConfig(ConfigModel):
    """Motion drive safety logic (:mod:`pilsim.platform.safety`)."""

    cushion_knee: Fraction = Field(
        default=0.80,
        description="DOF usage where the reference starts to be cushioned, fraction of excursion.",
    )
    cushion_ceiling: Fraction = Field(
        default=0.95,
        description="DOF usage the cushioned reference approaches, fraction of excursion.",
    )
    stroke_cushion_knee: Fraction = Field(
        default=0.80,
        description="Stroke usage where the reference starts to be pulled to neutral, fraction.",
    )
    stroke_cushion_ceiling: Fraction = Field(
        default=0.95, description="Stroke usage the cushioned reference approaches, fraction."
    )
    braking_fraction: float = Field(
        default=0.25,
        gt=0.0,
        le=1.0,
        description="Deceleration budget of the planned stop, fraction of each DOF limit.",
    )
    margin: float = Field(
        default=0.01,
        ge=0.0,
        lt=0.5,
        description="Part of every limit the governor keeps in reserve, fraction.",
    )

    @model_validator(mode="after")
    def _ordered(self) -> SafetyConfig:
        if self.cushion_knee >= self.cushion_ceiling:
            raise ValueError("cushion_knee must be below cushion_ceiling")
        if self.stroke_cushion_knee >= self.stroke_cushion_ceiling:
            raise ValueError("stroke_cushion_knee must be below stroke_cushion_ceiling")
        return self


class DynamicsConfig(ConfigModel):
    r"""Command delay τ1 and drive logic: position loop with feed-forward
    (:mod:`pilsim.platform.dynamics`, where the defaults are argued).

    .. math::

        \ddot q = a_{ff}\,\ddot q_r + k_v(v_{ff}\,\dot q_r - \dot q) + k_e(q_r - q)

    Defaults: τ1 = 34 ms (paper §3.1.3); f_n = 1.1 Hz, ζ = 0.4, full velocity and 60 %
    acceleration feed-forward, which puts the resonance of paper FIG 11 at 0.89 Hz.
    ``pil identify`` writes this table (``platform_fit.toml``) from describing functions.
    """

    command_delay_ms: float = Field(
        default=34.0,
        ge=0.0,
        le=10000.0,
        description="Command-path delay τ1 (paper §3.1.3), ms; rounded to whole frames.",
    )
    servo_mode: ServoMode = Field(
        default=ServoMode.DOF,
        description='Drive logic per pose DOF ("dof") or per actuator ("actuator").',
    )
    natural_frequency_hz: NaturalFrequency6 = Field(
        default=(1.1,) * 6,
        description="Position-loop natural frequency per DOF (surge…yaw) or per leg, Hz.",
    )
    damping_ratio: Damping6 = Field(
        default=(0.4,) * 6, description="Position-loop damping ratio per DOF or per leg, 1."
    )
    velocity_feedforward: Fraction6 = Field(
        default=(1.0,) * 6,
        description="Fraction of the commanded velocity fed forward per DOF or per leg (above 1: overdriven), 1.",
    )
    acceleration_feedforward: Fraction6 = Field(
        default=(0.6,) * 6,
        description="Fraction of the commanded acceleration fed forward per DOF or per leg (above 1: overdriven), 1.",
    )

    @property
    def command_delay_s(self) -> float:
        """τ1 in s."""
        return self.command_delay_ms * 1e-3

    @property
    def natural_frequency_radps(self) -> tuple[float, ...]:
        """ω_n in rad/s."""
        return tuple(2.0 * math.pi * f for f in self.natural_frequency_hz)


class SensorsConfig(ConfigModel):
    """Pilot location and seat accelerometer (:mod:`pilsim.platform.sensors`).

    Defaults: the captain sits left of the centreline, 0.4 m forward of the upper-joint
    centroid; the head 1.0 m above it, the seat accelerometer 0.3 m above it.
    """

    pilot_head_m: Vec3 = Field(
        default=(0.4, -0.5, -1.0),
        description="Pilot's head in the moving frame (x fwd, y right, z down), m.",
    )
    seat_position_m: Vec3 = Field(
        default=(0.4, -0.5, -0.3), description="Seat accelerometer in the moving frame, m."
    )
    seat_delay_ms: float = Field(
        default=67.0,
        ge=0.0,
        le=10000.0,
        description="Seat accelerometer delay τ2 (paper §3.1.2), ms; whole frames.",
    )
    seat_sample_rate_hz: Positive = Field(
        default=30.0,
        description="Seat accelerometer sample rate (test bench, sample-and-hold), Hz.",
    )
    seat_noise_mps2: float = Field(
        default=0.02,
        ge=0.0,
        le=1000.0,
        description="Seat accelerometer white noise, standard deviation per axis, m/s².",
    )


class PlatformConfig(ConfigModel):
    """The ``[platform]`` table."""

    geometry: GeometryConfig = Field(
        default_factory=ParametricGeometryConfig,
        description="Joint layout and stroke: parameters or explicit joints.",
    )
    limits: LimitsConfig = Field(
        default_factory=LimitsConfig, description="DOF and actuator limits."
    )
    safety: SafetyConfig = Field(default_factory=SafetyConfig, description="Safety logic.")
    dynamics: DynamicsConfig = Field(default_factory=DynamicsConfig, description="Delay and servo.")
    sensors: SensorsConfig = Field(
        default_factory=SensorsConfig, description="Pilot and seat sensor."
    )

    def joint_coordinates_m(self) -> tuple[np.ndarray, np.ndarray]:
        """Resolved joints, whatever form was given.

        Returns
        -------
        base_joints_m : ndarray, shape (6, 3)
            ``B_i`` in the platform inertial frame (x forward, y right, z down; z > 0), m.
        upper_joints_m : ndarray, shape (6, 3)
            ``P_i`` in the moving frame (origin at their centroid), m.
        """
        return self.geometry.joint_coordinates_m()
