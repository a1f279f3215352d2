"""How the default hexapod was sized, and the check that proves it.

Requirement: every single-axis excursion of paper TABLE 1 (surge ±1.4 m, sway ±1.2 m,
heave ±0.9 m, roll ±28°, pitch ±34°, yaw ±37°) must be reachable, along the whole path from
neutral, within the actuator strokes.

Sizing argument
---------------
1. Heave dominates the stroke. The legs of a hexapod stand steeply (here 23.5° from the
   vertical), so ±0.9 m of heave moves each leg by about ±0.8 m: any layout needs ≈1.6–1.7 m of
   stroke. A search over radii, pair separations and neutral height (minimising the stroke that
   covers all single-axis paths) confirmed the stroke hardly falls below 1.6 m for any layout.
2. A real actuator cannot retract shorter than its stroke plus a dead length (cylinder end caps,
   joints; ≈0.3–0.5 m), so with ≈1.7 m of stroke the shortest leg must be ≈2.1–2.2 m and the
   neutral leg ≈3 m. The published full-size layout (base radius ≈1.46 m, upper ≈0.71 m,
   neutral height ≈1.83 m, REFERENCE.md) has neutral legs of ≈2.1 m and therefore cannot
   reach ±0.9 m of heave; its neutral height must grow to ≈2.8 m.
3. Widening both circles (base 1.80 m, upper 1.00 m) keeps the legs steep (23.5° from the
   vertical) and improves the conditioning of the neutral Jacobian (condition number 3.5 instead
   of 4.3 for the published radii at the same height), giving roll/pitch/yaw more lever arm.
4. With 20° pair separations and neutral height 2.80 m the neutral leg is 3.053 m and the
   single-axis paths need 2.257–3.895 m. Choosing the stroke 2.20–3.95 m (1.75 m) leaves
   ≈0.055 m at each end: the worst single-axis excursion uses 94 % of the stroke, so TABLE 1
   is reachable with the stroke cushion (knee 80 %) only just active at the extremes.
5. Actuator velocity and acceleration: a single-axis TABLE 1 velocity (acceleration) anywhere
   on its path needs at most 0.57 m/s (9.3 m/s², heave at 1 g) of a leg; the defaults 0.7 m/s and
   12 m/s² leave ≈20 % headroom.

:func:`single_axis_stroke_usage` is the check (used by the tests).
"""

from __future__ import annotations

import numpy as np

from pilsim.platform.geometry import HexapodGeometry
from pilsim.platform.kinematics import inverse_kinematics


def single_axis_paths(excursion: np.ndarray, n_points: int = 101) -> np.ndarray:
    """Poses along each single-axis path from −limit to +limit, shape ``(6, n_points, 6)``."""
    exc = np.asarray(excursion, dtype=float)
    frac = np.linspace(-1.0, 1.0, n_points)
    poses = np.zeros((6, n_points, 6))
    for axis in range(6):
        poses[axis, :, axis] = frac * exc[axis]
    return poses


def single_axis_stroke_usage(
    geometry: HexapodGeometry, excursion: np.ndarray, n_points: int = 101
) -> np.ndarray:
    """Peak stroke usage along each single-axis excursion path, per axis, shape ``(6,)``.

    A value ≤ 1 means the whole path from −limit to +limit of that axis (others at neutral)
    stays within the actuator strokes.
    """
    poses = single_axis_paths(excursion, n_points)
    lengths = inverse_kinematics(poses, geometry).leg_length_m  # (6, n, 6)
    return np.max(geometry.stroke_usage(lengths), axis=(1, 2))
