"""Strip layout and strip loads: the uniform part is split off exactly and counted once."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pilsim.disturbance import (
    StripLayout,
    Surface,
    body_to_ned,
    cross_plane_strip_loads,
    panel_strips,
    strip_loads,
)
from pilsim.scenario.wake import FollowerConfig

RHO, V = 0.9048, 148.5


@pytest.fixture(scope="module")
def layout() -> StripLayout:
    return StripLayout.from_config(FollowerConfig())


def test_panel_strips_carry_the_area_and_put_the_mac_at_the_aerodynamic_centre():
    panel = panel_strips(span_m=34.32, area_m2=124.6, taper_ratio=0.2, sweep_deg=25.0, strips=40, symmetric=True)
    assert (panel.chord_m * panel.width_m).sum() == pytest.approx(124.6, rel=1e-12)  # chord linear on each strip
    # Sweep moves the quarter-chord line forward inboard of the MAC station and aft outboard.
    stations = np.abs(panel.station_m)
    mac_station = 34.32 / 6.0 * (1.0 + 0.4) / 1.2
    assert np.all((stations < mac_station) == (panel.x_offset_m > 0.0))
    fin = panel_strips(span_m=7.2, area_m2=26.44, taper_ratio=0.3, sweep_deg=35.0, strips=10, symmetric=False)
    assert (fin.chord_m * fin.width_m).sum() == pytest.approx(26.44, rel=1e-12)
    assert fin.station_m.min() > 0.0 and fin.station_m.max() < 7.2


def test_layout_is_symmetric_and_weights_are_normalised(layout):
    f = FollowerConfig()
    assert layout.n_strips == f.wing_strips + f.h_tail_strips + f.fin_strips
    np.testing.assert_allclose(layout.uniform_weights.sum(axis=0), 1.0, rtol=1e-12)
    wing = layout.surface_selector[Surface.WING] > 0
    assert layout.position_body_m[wing, 1].sum() == pytest.approx(0.0, abs=1e-12)
    fin = layout.surface_selector[Surface.FIN] > 0
    assert np.all(layout.position_body_m[fin, 2] < f.fin_root_z_m)  # the fin stands above its root


@pytest.mark.parametrize("velocity", [(0.0, 0.0, 3.0), (0.0, -2.0, 0.0), (1.5, 2.5, -4.0)])
def test_uniform_field_gives_no_strip_loads_and_all_of_it_as_wind(layout, velocity):
    induced = np.tile(velocity, (layout.n_strips, 1))
    loads = strip_loads(layout, induced, air_density_kgpm3=RHO, true_airspeed_mps=V)
    np.testing.assert_allclose(loads.uniform_body_mps, velocity, rtol=1e-12, atol=1e-12)
    # Scale: the tail alone would see l_t q S_t a_t |v|/V if the strips counted it again.
    f = FollowerConfig()
    scale = f.h_tail_arm_m * 0.5 * RHO * V * f.h_tail_area_m2 * f.h_tail_lift_slope_per_rad * np.linalg.norm(velocity)
    np.testing.assert_allclose(loads.moment_body_nm, 0.0, atol=1e-12 * scale)
    np.testing.assert_allclose(loads.force_body_n, 0.0, atol=1e-12 * scale)


def test_far_vortex_is_nearly_uniform_and_goes_to_the_wind(layout):
    # One potential vortex 2 km to the right, in the wing plane: over 34 m the field changes by
    # ~2 %, so the strip moments are ~2 % of what the uniform part would give on the strips.
    distance, gamma = 2000.0, 400.0
    p = layout.position_body_m
    dy, dz = p[:, 1] - distance, p[:, 2]
    k = gamma / (2.0 * math.pi * (dy * dy + dz * dz))
    induced = np.column_stack((np.zeros(len(p)), -k * dz, k * dy))
    loads = strip_loads(layout, induced, air_density_kgpm3=RHO, true_airspeed_mps=V)
    at_cg = np.array([0.0, 0.0, -gamma / (2.0 * math.pi * distance)])
    # (The fin, a few metres above the CG, sees a little sidewash: 0.25 % of w here.)
    np.testing.assert_allclose(loads.uniform_body_mps, at_cg, rtol=0.02, atol=0.01 * abs(at_cg[2]))
    # The moments the strips would give with the uniform part left in (no subtraction).
    naive_m = np.cross(p, 0.5 * RHO * V * (layout.effectiveness_m2 * (induced * layout.normal_body).sum(1))[:, None]
                       * layout.normal_body).sum(axis=0)
    assert abs(loads.moment_body_nm[1]) < 0.03 * abs(naive_m[1])
    assert abs(loads.moment_body_nm[0]) < 0.03 * abs(naive_m[1])


def test_cross_plane_form_equals_the_reference_form(layout):
    rng = np.random.default_rng(7)
    lateral, vertical = rng.normal(size=layout.n_strips), rng.normal(size=layout.n_strips)
    rotation = body_to_ned(np.array([0.3, -0.2, 1.1]))
    e_a, e_b = rotation[1], rotation[2]
    fast = cross_plane_strip_loads(layout, lateral, vertical, lateral_axis_body=e_a, vertical_axis_body=e_b,
                                   air_density_kgpm3=RHO, true_airspeed_mps=V)
    reference = strip_loads(layout, np.outer(lateral, e_a) + np.outer(vertical, e_b),
                            air_density_kgpm3=RHO, true_airspeed_mps=V)
    # Forces sum to zero by construction, so they compare against the strip force scale.
    force_scale = 0.5 * RHO * V * layout.effectiveness_m2.max()
    for name, scale in (("force_body_n", force_scale), ("moment_body_nm", None), ("uniform_body_mps", None),
                        ("moment_by_surface_nm", None)):
        a, b = getattr(fast, name), getattr(reference, name)
        np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-10 * (scale or np.abs(b).max()), err_msg=name)
    np.testing.assert_allclose(fast.moment_by_surface_nm.sum(axis=0), fast.moment_body_nm, rtol=1e-12)


def test_shape_check_names_the_expected_shape(layout):
    with pytest.raises(ValueError, match=rf"expected \({layout.n_strips}, 3\)"):
        strip_loads(layout, np.zeros((3, 3)), air_density_kgpm3=RHO, true_airspeed_mps=V)
