"""Transformation of cueing signals into the platform inertial frame (paper §2.3).

Platform inertial frame: x forward, y right, z down (DESIGN.md). The platform attitude is the
Euler set (φ, θ, ψ) with rotation R = Rz(ψ)·Ry(θ)·Rx(φ) from the moving (cabin) frame to the
inertial frame. Scalar functions of floats; the ``*_nb`` names are the same source compiled by
numba for :mod:`pilsim.cueing.kernel`.
"""

from __future__ import annotations

import math

import numpy as np

from pilsim.frames import rotation_rows
from pilsim.jit import njit
from pilsim.units import G0_MPS2

__all__ = ["body_rates_to_euler_rates", "rotation_matrix", "specific_force_to_inertial_acceleration"]


def rotation_matrix(phi_rad: float, theta_rad: float, psi_rad: float) -> np.ndarray:
    """R = Rz(ψ)·Ry(θ)·Rx(φ), cabin frame -> platform inertial frame, shape (3, 3)
    (:func:`pilsim.frames.rotation_rows`)."""
    return np.array(rotation_rows(phi_rad, theta_rad, psi_rad))


def specific_force_to_inertial_acceleration(
    fx: float, fy: float, fz: float, phi_rad: float, theta_rad: float, psi_rad: float
) -> tuple[float, float, float]:
    """Inertial acceleration that makes the cabin sense the specific force f.

    .. math::

        \\mathbf a = R(\\phi, \\theta, \\psi)\\, \\mathbf f + \\mathbf g, \\qquad
        \\mathbf g = (0, 0, +g_0)

    (z down), so level flight, f = (0, 0, -g0) at neutral attitude, gives a = 0.
    """
    sf, cf = math.sin(phi_rad), math.cos(phi_rad)
    st, ct = math.sin(theta_rad), math.cos(theta_rad)
    sp, cp = math.sin(psi_rad), math.cos(psi_rad)
    # Rows of R written out: this runs every frame and numpy on 3x3 costs more than the arithmetic.
    ax = ct * cp * fx + (sf * st * cp - cf * sp) * fy + (cf * st * cp + sf * sp) * fz
    ay = ct * sp * fx + (sf * st * sp + cf * cp) * fy + (cf * st * sp - sf * cp) * fz
    az = -st * fx + sf * ct * fy + cf * ct * fz + G0_MPS2
    return ax, ay, az


def body_rates_to_euler_rates(
    p: float, q: float, r: float, phi_rad: float, theta_rad: float
) -> tuple[float, float, float]:
    """Euler-angle rates of the platform that reproduce the body rates (p, q, r).

    .. math::

        \\dot\\phi = p + (q \\sin\\phi + r \\cos\\phi) \\tan\\theta, \\quad
        \\dot\\theta = q \\cos\\phi - r \\sin\\phi, \\quad
        \\dot\\psi = (q \\sin\\phi + r \\cos\\phi) / \\cos\\theta

    Singular at θ = ±90 deg, far outside any platform's pitch envelope.
    """
    sf, cf = math.sin(phi_rad), math.cos(phi_rad)
    ct = math.cos(theta_rad)
    qr = q * sf + r * cf
    return p + qr * math.sin(theta_rad) / ct, q * cf - r * sf, qr / ct


specific_force_to_inertial_acceleration_nb = njit(specific_force_to_inertial_acceleration)
body_rates_to_euler_rates_nb = njit(body_rates_to_euler_rates)
