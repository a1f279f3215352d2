"""The one rotation of pilsim against scipy's, and its scalar and array forms against each other."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from pilsim.cueing.frames import rotation_matrix as cabin_rotation
from pilsim.disturbance.geometry import body_to_ned
from pilsim.frames import rotation_matrix, rotation_rows
from pilsim.platform import rotation_matrix as platform_rotation

_ANGLE = st.floats(min_value=-4.0 * math.pi, max_value=4.0 * math.pi, allow_nan=False)


@settings(max_examples=300, deadline=None)
@given(_ANGLE, _ANGLE, _ANGLE)
def test_rotation_is_scipys_zyx_sequence(phi, theta, psi):
    expected = Rotation.from_euler("ZYX", [psi, theta, phi]).as_matrix()
    np.testing.assert_allclose(rotation_matrix(np.array([phi, theta, psi])), expected, rtol=0.0, atol=1e-14)


@settings(max_examples=300, deadline=None)
@given(_ANGLE, _ANGLE, _ANGLE)
def test_scalar_rows_and_array_form_agree_to_the_bit(phi, theta, psi):
    rows = np.array(rotation_rows(phi, theta, psi))
    assert np.array_equal(rows, rotation_matrix(np.array([phi, theta, psi])))
    # Every former copy is now this one.
    for other in (cabin_rotation(phi, theta, psi), body_to_ned(np.array([phi, theta, psi])),
                  platform_rotation(np.array([phi, theta, psi]))):
        assert np.array_equal(rows, other)


def test_array_form_keeps_leading_shapes_and_is_orthonormal():
    angles = np.random.default_rng(3).uniform(-3.0, 3.0, size=(4, 5, 3))
    rot = rotation_matrix(angles)
    assert rot.shape == (4, 5, 3, 3)
    identity = np.einsum("...ji,...jk->...ik", rot, rot)
    np.testing.assert_allclose(identity, np.broadcast_to(np.eye(3), identity.shape), atol=1e-14)
    np.testing.assert_allclose(np.linalg.det(rot), 1.0, atol=1e-13)


def test_small_roll_turns_body_y_towards_earth_down():
    # A positive roll (right wing down) turns the body y axis towards +z (down) in NED.
    rot = rotation_matrix(np.array([0.1, 0.0, 0.0]))
    np.testing.assert_allclose(rot @ np.array([0.0, 1.0, 0.0]), [0.0, math.cos(0.1), math.sin(0.1)], atol=1e-15)
