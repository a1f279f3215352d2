"""Cockpit specific force, paper Eq. 1 and Eq. 2, against independent computations."""

from __future__ import annotations

import numpy as np
import pytest

from pilsim.cueing import (
    cockpit_specific_force,
    cockpit_specific_force_full,
    cockpit_specific_force_simplified,
)


def _eq1_independent(f, w, wd, r):
    # Vector triple product expansion w x (w x r) = w (w . r) - r |w|^2, and a determinant-free
    # cross product via the Levi-Civita symbol: independent of both np.cross and the implementation.
    eps = np.zeros((3, 3, 3))
    eps[0, 1, 2] = eps[1, 2, 0] = eps[2, 0, 1] = 1.0
    eps[0, 2, 1] = eps[2, 1, 0] = eps[1, 0, 2] = -1.0
    centripetal = w * np.dot(w, r) - r * np.dot(w, w)
    tangential = np.einsum("ijk,j,k->i", eps, wd, r)
    return f + centripetal + tangential


def test_full_model_matches_independent_computation_on_random_vectors():
    rng = np.random.default_rng(1)
    for _ in range(200):
        f, w, wd, r = (rng.normal(size=3) * scale for scale in (5.0, 1.0, 3.0, 10.0))
        np.testing.assert_allclose(
            cockpit_specific_force_full(f, w, wd, r), _eq1_independent(f, w, wd, r), rtol=0, atol=1e-12
        )


def test_full_model_on_stacks_equals_row_by_row():
    rng = np.random.default_rng(2)
    f, w, wd, r = (rng.normal(size=(50, 3)) for _ in range(4))
    stacked = cockpit_specific_force("full", f, w, wd, r)
    rows = np.array([_eq1_independent(*(a[k] for a in (f, w, wd, r))) for k in range(50)])
    np.testing.assert_allclose(stacked, rows, rtol=0, atol=1e-12)


def test_simplified_equals_full_when_lever_arm_is_along_x():
    rng = np.random.default_rng(3)
    for _ in range(200):
        f, w, wd = rng.normal(size=3) * 5, rng.normal(size=3), rng.normal(size=3) * 3
        r = np.array([rng.normal() * 20.0, 0.0, 0.0])
        np.testing.assert_allclose(
            cockpit_specific_force_simplified(f, w, wd, r),
            cockpit_specific_force_full(f, w, wd, r),
            rtol=0,
            atol=1e-12,
        )


def test_simplified_drops_exactly_the_r_y_r_z_terms():
    # Eq. 1 is linear in r, so Eq. 1 - Eq. 2 must be exactly the lever-arm terms of (0, r_y, r_z).
    rng = np.random.default_rng(4)
    f, w, wd = rng.normal(size=3), rng.normal(size=3), rng.normal(size=3)
    r = np.array([15.0, 0.4, -1.2])
    diff = cockpit_specific_force_full(f, w, wd, r) - cockpit_specific_force_simplified(f, w, wd, r)
    dropped = _eq1_independent(np.zeros(3), w, wd, np.array([0.0, r[1], r[2]]))
    np.testing.assert_allclose(diff, dropped, rtol=0, atol=1e-12)


def test_known_case_pure_yaw_rate_gives_centripetal_pull_aft():
    # r = 10 m ahead, yaw rate 0.5 rad/s: f_x changes by -r_x r^2 = -2.5 m/s^2, nothing else.
    out = cockpit_specific_force_full([0.0, 0.0, -9.81], [0.0, 0.0, 0.5], [0.0, 0.0, 0.0], [10.0, 0.0, 0.0])
    np.testing.assert_allclose(out, [-2.5, 0.0, -9.81], atol=1e-15)


def test_bad_model_and_shape_are_rejected():
    with pytest.raises(ValueError, match="full"):
        cockpit_specific_force("approx", np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3))
    with pytest.raises(ValueError, match="shape"):
        cockpit_specific_force("full", np.zeros(2), np.zeros(3), np.zeros(3), np.zeros(3))
