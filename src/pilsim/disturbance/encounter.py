r"""The wake-vortex encounter as a stepped block: follower state in, loads and wind out.

One frame (:func:`wake_response`):

1. vortex age :math:`t = t_{ref,age} + (t_{sim} - t_{ref})`, circulation
   :math:`\Gamma = \Gamma_0 \Gamma^*(t/t_0)` and the descent since the reference time
   (:mod:`pilsim.disturbance.decay`);
2. every strip's quarter-chord point and the CG in the wake frame,
   :math:`r_w = R_{wn}(p_{cg} - p_{pair}) + R_{wn} R_{nb} r_b`
   (:mod:`pilsim.disturbance.geometry`);
3. the pair's induced velocity there (:mod:`pilsim.disturbance.vortex`), turned into body
   axes with the follower's attitude, :math:`v_b = (R_{wn} R_{nb})^T v_w`;
4. strip loads of the non-uniform part and the uniform part :math:`\bar v`
   (:mod:`pilsim.disturbance.strips`); :math:`\bar v` goes to JSBSim as the wind
   :math:`R_{nb}\bar v` (NED), the strip moments (and their net force, zero by construction)
   as external loads. Nothing is counted twice.

Sign convention: body x forward, y right, z down; a positive rolling moment L rolls the right
wing down. Centred on the port vortex (turning clockwise seen from behind) the follower's left
wing meets upwash and its right wing downwash, so L > 0: the vortex rolls it with its own
sense of rotation.

The follower flies with the true airspeed of its calibrated airspeed in the ISA at its
altitude, and the ISA density there (JSBSim's default atmosphere). Limits: the pair does not
drift with a steady wind, does not spread, link or feel the ground, and its age is the same
all along its axis (at an angled crossing the age changes by b/V_generator across the
follower, a fraction of a second).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from pilsim.disturbance.atmosphere import isa_density_kgpm3, true_airspeed_mps
from pilsim.disturbance.decay import (
    DecayParameters,
    circulation_ratio,
    descent_per_spacing,
)
from pilsim.disturbance.geometry import EncounterFrame, body_to_ned, encounter_frame
from pilsim.disturbance.loads import zero_vector
from pilsim.disturbance.strips import StripLayout, cross_plane_strip_loads
from pilsim.disturbance.vortex import (
    VortexPair,
    pair_velocity_mps,
    root_circulation_m2ps,
    vortex_spacing_m,
)
from pilsim.scenario.wake import EncounterConfig, GeneratorConfig, WakeConfig
from pilsim.signals import AircraftMotion, ExternalLoads


@dataclass(frozen=True, slots=True)
class WakeEncounterParameters:
    """Everything :func:`wake_response` needs, resolved to SI once.

    Attributes
    ----------
    pair : VortexPair
        The generator's vortex pair.
    decay : DecayParameters
        Circulation decay with age.
    layout : StripLayout
        The follower's strips.
    encounter : EncounterConfig
        Encounter geometry, used when the frame is fixed at the first step.
    sample_points_body_m : ndarray, shape (n + 1, 3)
        Strip quarter-chord points, then the CG (the last row, for the diagnostics).
    """

    pair: VortexPair
    decay: DecayParameters
    layout: StripLayout
    encounter: EncounterConfig
    sample_points_body_m: np.ndarray

    @classmethod
    def from_config(cls, wake: WakeConfig) -> WakeEncounterParameters:
        """Resolve ``[disturbance.wake]``."""
        pair = generator_pair(wake)
        layout = StripLayout.from_config(wake.follower)
        points = np.vstack((layout.position_body_m, np.zeros((1, 3))))
        points.flags.writeable = False
        return cls(
            pair=pair,
            decay=DecayParameters.from_config(
                wake.vortex, spacing_m=pair.spacing_m, descent_speed_mps=pair.descent_speed_mps
            ),
            layout=layout,
            encounter=wake.encounter,
            sample_points_body_m=points,
        )


def generator_pair(wake: WakeConfig) -> VortexPair:
    """Return the vortex pair of the configured generator (ISA where an altitude is given)."""
    gen: GeneratorConfig = wake.generator
    density = gen.air_density_kgpm3 if gen.air_density_kgpm3 is not None else isa_density_kgpm3(gen.altitude_m)
    if gen.true_airspeed_mps is not None:
        speed = gen.true_airspeed_mps
    else:
        speed = true_airspeed_mps(gen.calibrated_airspeed_mps, gen.altitude_m)
    spacing = vortex_spacing_m(gen.span_m)
    return VortexPair(
        profile=wake.vortex.profile,
        spacing_m=spacing,
        root_circulation_m2ps=root_circulation_m2ps(
            mass_kg=gen.mass_kg, air_density_kgpm3=density, true_airspeed_mps=speed, spacing_m=spacing
        ),
        core_radius_m=wake.core_radius_m,
    )


@dataclass(frozen=True, slots=True)
class WakeDiagnostics:
    """What one frame of the encounter looked like (for the log).

    Attributes
    ----------
    time_s, age_s : float
        Simulation time and vortex age (negative: not generated yet).
    circulation_m2ps : float
        Circulation of each vortex.
    port_offset_m, starboard_offset_m : ndarray, shape (2,)
        The follower's CG relative to each core in the wake frame: (lateral, to the generator's
        right; vertical, down).
    induced_cg_body_mps : ndarray, shape (3,)
        Induced velocity at the CG, body axes.
    wind_ned_mps : ndarray, shape (3,)
        The uniform part handed to JSBSim, NED.
    force_body_n, moment_body_nm : ndarray, shape (3,)
        Strip loads.
    moment_by_surface_nm : ndarray, shape (3, 3)
        Strip moments of wing, horizontal tail and fin.
    """

    time_s: float
    age_s: float
    circulation_m2ps: float
    port_offset_m: np.ndarray
    starboard_offset_m: np.ndarray
    induced_cg_body_mps: np.ndarray
    wind_ned_mps: np.ndarray
    force_body_n: np.ndarray
    moment_body_nm: np.ndarray
    moment_by_surface_nm: np.ndarray

    def as_dict(self) -> dict[str, Any]:
        """Return JSON-compatible values (arrays as lists)."""
        return {
            name: (value.tolist() if isinstance(value, np.ndarray) else value)
            for name, value in ((n, getattr(self, n)) for n in self.__slots__)
        }


def wake_response(
    params: WakeEncounterParameters, frame: EncounterFrame, motion: AircraftMotion, time_s: float
) -> tuple[ExternalLoads, WakeDiagnostics]:
    """Return the wake's loads on the follower and the frame's diagnostics (module docstring).

    Parameters
    ----------
    params : WakeEncounterParameters
        Pair, decay and strips.
    frame : EncounterFrame
        The wake frame fixed at the first step.
    motion : AircraftMotion
        The follower's state (position, attitude, calibrated airspeed, altitude are used).
    time_s : float
        Simulation time of the frame.
    """
    pair = params.pair
    t0_s = pair.time_scale_s
    age_s = frame.age_s(time_s)
    circulation = pair.root_circulation_m2ps * circulation_ratio(params.decay, age_s / t0_s)
    descent_m = pair.spacing_m * (
        descent_per_spacing(params.decay, age_s / t0_s) - descent_per_spacing(params.decay, frame.reference_age_s / t0_s)
    )
    body_ned = body_to_ned(motion.attitude_rad)
    wake_body = frame.ned_to_wake @ body_ned
    cg_rel = motion.position_ned_m - frame.pair_centre_ned_m
    cg_wake = frame.ned_to_wake @ cg_rel
    cg_wake[2] -= descent_m  # the pair sank by descent_m (z down), so the follower is that much higher
    half = 0.5 * pair.spacing_m
    port = np.array([cg_wake[1] + half, cg_wake[2]])
    starboard = np.array([cg_wake[1] - half, cg_wake[2]])

    if circulation == 0.0:
        zero = zero_vector()
        loads = ExternalLoads(force_body_n=zero, moment_body_nm=zero.copy(), wind_ned_mps=zero.copy())
        induced_cg = zero_vector()
        by_surface = np.zeros((3, 3))
    else:
        yz = params.sample_points_body_m @ wake_body[1:].T + cg_wake[1:]
        v_y, v_z = pair_velocity_mps(
            pair.profile, yz[:, 0], yz[:, 1],
            circulation_m2ps=circulation, spacing_m=pair.spacing_m, core_radius_m=pair.core_radius_m,
        )
        # v_body = (R_wn R_nb)^T v_wake = v_y e_y + v_z e_z with the wake axes in body components
        # (rows of R_wn R_nb); the field has no axial component.
        lateral_axis, vertical_axis = wake_body[1], wake_body[2]
        strips = cross_plane_strip_loads(
            params.layout,
            v_y[:-1],
            v_z[:-1],
            lateral_axis_body=lateral_axis,
            vertical_axis_body=vertical_axis,
            air_density_kgpm3=isa_density_kgpm3(motion.altitude_m),
            true_airspeed_mps=true_airspeed_mps(motion.calibrated_airspeed_mps, motion.altitude_m),
        )
        loads = ExternalLoads(
            force_body_n=strips.force_body_n,
            moment_body_nm=strips.moment_body_nm,
            wind_ned_mps=body_ned @ strips.uniform_body_mps,
        )
        induced_cg = v_y[-1] * lateral_axis + v_z[-1] * vertical_axis
        by_surface = strips.moment_by_surface_nm
    diagnostics = WakeDiagnostics(
        time_s=time_s,
        age_s=age_s,
        circulation_m2ps=circulation,
        port_offset_m=port,
        starboard_offset_m=starboard,
        induced_cg_body_mps=induced_cg,
        wind_ned_mps=loads.wind_ned_mps,
        force_body_n=loads.force_body_n,
        moment_body_nm=loads.moment_body_nm,
        moment_by_surface_nm=by_surface,
    )
    return loads, diagnostics


class WakeEncounter:
    """Stepped wake-vortex encounter block.

    The wake frame is fixed from the follower's state at the first :meth:`step` (or an explicit
    :meth:`reset`); every later step is the pure :func:`wake_response` of that frame.

    Parameters
    ----------
    params : WakeEncounterParameters
        Resolved parameters.

    Attributes
    ----------
    frame : EncounterFrame or None
        State: the wake frame, None before the first step.
    diagnostics : WakeDiagnostics or None
        The last frame's diagnostics.

    Examples
    --------
    >>> block = WakeEncounter.from_config(WakeConfig(enabled=True))  # doctest: +SKIP
    >>> loads = block.step(motion, motion.time_s)                     # doctest: +SKIP
    """

    def __init__(self, params: WakeEncounterParameters) -> None:
        self.params = params
        self.frame: EncounterFrame | None = None
        self.diagnostics: WakeDiagnostics | None = None

    @classmethod
    def from_config(cls, wake: WakeConfig) -> WakeEncounter:
        """Build the block from ``[disturbance.wake]``."""
        return cls(WakeEncounterParameters.from_config(wake))

    def reset(self, motion: AircraftMotion, time_s: float) -> None:
        """Fix the wake frame from the follower's current state (its initial track)."""
        self.frame = encounter_frame(
            self.params.encounter,
            position_ned_m=motion.position_ned_m,
            velocity_ned_mps=body_to_ned(motion.attitude_rad) @ motion.velocity_body_mps,
            heading_rad=float(motion.attitude_rad[2]),
            time_s=time_s,
        )
        self.diagnostics = None

    def step(self, motion: AircraftMotion, time_s: float) -> ExternalLoads:
        """Return the wake's loads and wind for the frame at ``time_s`` (see :func:`wake_response`)."""
        if self.frame is None:
            self.reset(motion, time_s)
        loads, self.diagnostics = wake_response(self.params, self.frame, motion, time_s)  # type: ignore[arg-type]
        return loads
