"""Inverse/forward kinematics against hand-derived cases and as a round trip."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pilsim.platform import (
    HexapodGeometry,
    forward_kinematics,
    inverse_kinematics,
    leg_terms,
)
from pilsim.platform.frame_kinematics import leg_lengths_into, leg_terms_into
from pilsim.platform.kinematics import rotation_matrix
from pilsim.scenario.platform import PlatformConfig

GEOMETRY = HexapodGeometry.from_config(PlatformConfig())
EXCURSION = np.array([1.4, 1.2, 0.9, math.radians(28), math.radians(34), math.radians(37)])


def _twisted_layout(
    r_base: float, r_upper: float, twist_rad: float, height: float
) -> HexapodGeometry:
    """Six-fold symmetric layout: every leg maps onto the next by a 60° yaw."""
    k = np.arange(6) * math.pi / 3
    base = np.column_stack((r_base * np.cos(k), r_base * np.sin(k), np.full(6, height)))
    upper = np.column_stack(
        (r_upper * np.cos(k + twist_rad), r_upper * np.sin(k + twist_rad), np.zeros(6))
    )
    return HexapodGeometry(base, upper, 1.0, 5.0)


def test_pure_yaw_of_symmetric_layout_gives_equal_legs_of_hand_value() -> None:
    geo = _twisted_layout(1.5, 0.8, math.radians(25), 2.0)
    psi = math.radians(10)
    lengths = inverse_kinematics(np.array([0, 0, 0, 0, 0, psi]), geo).leg_length_m
    # |Rz(ψ)P − B|² = r_P² + r_B² − 2 r_P r_B cos(twist + ψ) + h²
    hand = math.sqrt(0.8**2 + 1.5**2 - 2 * 0.8 * 1.5 * math.cos(math.radians(35)) + 2.0**2)
    assert np.max(np.abs(lengths - hand)) < 1e-12


def test_pure_heave_and_yaw_of_default_layout_match_hand_values() -> None:
    # Leg 0 joins the base joint at 60° − 10° to the upper joint at 10° (module docstring).
    r_b, r_p, h = 1.80, 1.00, 2.80
    d0 = math.radians(10 - 50)
    for z in (-0.5, 0.3):
        lengths = inverse_kinematics(np.array([0, 0, z, 0, 0, 0]), GEOMETRY).leg_length_m
        hand = math.sqrt(r_p**2 + r_b**2 - 2 * r_p * r_b * math.cos(d0) + (h - z) ** 2)
        assert np.max(np.abs(lengths - hand)) < 1e-12
    psi = math.radians(12)
    lengths = inverse_kinematics(np.array([0, 0, 0, 0, 0, psi]), GEOMETRY).leg_length_m
    even = math.sqrt(r_p**2 + r_b**2 - 2 * r_p * r_b * math.cos(d0 + psi) + h**2)
    odd = math.sqrt(r_p**2 + r_b**2 - 2 * r_p * r_b * math.cos(-d0 + psi) + h**2)
    assert np.max(np.abs(lengths[0::2] - even)) < 1e-12
    assert np.max(np.abs(lengths[1::2] - odd)) < 1e-12


def test_rotation_order_is_z_y_x() -> None:
    phi, theta, psi = 0.3, -0.2, 0.5

    def rx(a: float) -> np.ndarray:
        return np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])

    def ry(a: float) -> np.ndarray:
        return np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])

    def rz(a: float) -> np.ndarray:
        return np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])

    expected = rz(psi) @ ry(theta) @ rx(phi)
    assert np.max(np.abs(rotation_matrix(np.array([phi, theta, psi])) - expected)) < 1e-15


def _trajectory(t: float) -> np.ndarray:
    return np.array(
        [
            0.2 * math.sin(t),
            0.1 * math.cos(1.3 * t),
            0.05 * t,
            0.2 * math.sin(0.7 * t),
            0.1 * math.cos(t),
            0.3 * math.sin(2 * t),
        ]
    )


def test_leg_rates_and_accelerations_match_finite_differences() -> None:
    t, h = 0.7, 1e-5
    q = _trajectory(t)
    qd = (_trajectory(t + h) - _trajectory(t - h)) / (2 * h)
    qdd = (_trajectory(t + h) - 2 * q + _trajectory(t - h)) / h**2
    kin = inverse_kinematics(q, GEOMETRY, qd, qdd)

    def lengths(tt: float) -> np.ndarray:
        return inverse_kinematics(_trajectory(tt), GEOMETRY).leg_length_m

    rate_fd = (lengths(t + h) - lengths(t - h)) / (2 * h)
    acc_fd = (lengths(t + h) - 2 * lengths(t) + lengths(t - h)) / h**2
    assert np.max(np.abs(kin.leg_rate_mps - rate_fd)) < 1e-8
    assert np.max(np.abs(kin.leg_acceleration_mps2 - acc_fd)) < 1e-4


@pytest.mark.slow
def test_single_pose_kernel_equals_batched_kinematics() -> None:
    rng = np.random.default_rng(3)
    upper, base = np.array(GEOMETRY.upper_joints_m), np.array(GEOMETRY.base_joints_m)
    p_sq = np.sum(upper * upper, axis=1)
    for _ in range(20):
        q = rng.uniform(-0.5, 0.5, 6) * EXCURSION
        v = rng.normal(size=6)
        got = (np.empty(6), np.empty((6, 6)), np.empty(6), np.empty(6))
        leg_terms_into(upper, base, p_sq, q, v, *got)
        for value, ref in zip(got, leg_terms(q, v, GEOMETRY), strict=True):
            assert np.max(np.abs(value - ref)) < 1e-12
        lengths = np.empty(6)
        leg_lengths_into(upper, base, q / 2.0, 2.0, lengths)  # the scale is applied to the pose
        assert np.max(np.abs(lengths - leg_terms(q, v, GEOMETRY)[0])) < 1e-12


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-0.6, 0.6), min_size=6, max_size=6))
def test_forward_after_inverse_returns_the_pose(fractions: list[float]) -> None:
    pose = np.array(fractions) * EXCURSION
    lengths = inverse_kinematics(pose, GEOMETRY).leg_length_m
    usage = GEOMETRY.stroke_usage(lengths)
    if np.max(usage) > 1.0:  # outside the workspace: nothing to recover
        return
    recovered = forward_kinematics(lengths, GEOMETRY)
    assert np.max(np.abs(recovered - pose)) < 1e-9


def test_forward_kinematics_rejects_unreachable_lengths() -> None:
    with pytest.raises(ValueError, match="did not converge"):
        forward_kinematics(np.full(6, 0.1), GEOMETRY)
