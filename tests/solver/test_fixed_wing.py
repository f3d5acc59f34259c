"""The rotor lattice run as a fixed wing in steady flow against vortex-lattice lift slopes.

Converged vortex-lattice lift slopes of flat rectangular wings: 3.65 /rad for aspect ratio
4 and 4.62 /rad for aspect ratio 8 (Helmbold's elliptic-wing formula lies ~5 % higher).
The wake is convected with the free stream for 20 chords (80 or 120 steps of c/4), long
enough for the starting vortex to leave no trace on the loads.
"""

import math

import pytest

from rotor_gym import FixedWing, Simulation, SolverSettings


def lift_slope(aspect_ratio, n_steps, buffer_rows=100000, alpha_deg=2.0, wake_model="vorton", wake_core_over_chord=None):
    c, u = 1.0, 10.0
    wing = FixedWing(span_m=aspect_ratio * c, chord_m=c)
    settings = SolverSettings(n_chordwise=8, n_spanwise=32, free_wake=False, buffer_rows=buffer_rows,
                              root_vortex="free", max_wake_age_revs=None, wake_model=wake_model,
                              wake_core_over_chord=wake_core_over_chord)
    sim = Simulation(wing, alpha_deg, settings, freestream_m_s=(0.0, -u, 0.0), dt_s=c / (4 * u))
    for _ in range(n_steps):
        loads = sim.step()
    q = 0.5 * wing.air_density_kg_m3 * u**2
    return loads.thrust_n / (q * wing.area_m2) / math.radians(alpha_deg)


@pytest.mark.parametrize("aspect_ratio,expected,steps", [(4.0, 3.65, 80), (8.0, 4.62, 120)])
def test_lift_slope_of_rectangular_wing_with_ring_wake(aspect_ratio, expected, steps):
    assert abs(lift_slope(aspect_ratio, steps) / expected - 1.0) < 0.02


def test_lift_slope_with_particle_wake_behind_a_ring_buffer():
    """Rows older than two chords become particles: the loads must not notice."""
    rings = lift_slope(4.0, 80)
    particles = lift_slope(4.0, 80, buffer_rows=8)
    assert abs(particles / 3.65 - 1.0) < 0.02
    assert abs(particles / rings - 1.0) < 0.01


@pytest.mark.parametrize("wake_model", ["vorton", "panel"])
def test_a_wake_core_does_not_change_a_steady_wings_lift(wake_model):
    """In steady flow the wake's first spanwise filament cancels the bound trailing-edge
    filament it lies on; the two keep one core, so a thick wake core (0.1 c, where the last
    panel's collocation points are c/32 from the trailing edge) leaves the lift slope as it is
    (it fell by 57 % when the wake's filament took the wake's core)."""
    assert abs(lift_slope(4.0, 80, wake_model=wake_model, wake_core_over_chord=0.1) / lift_slope(4.0, 80) - 1.0) < 0.01


def test_lift_is_linear_and_odd_in_angle_of_attack():
    up = lift_slope(4.0, 60, alpha_deg=4.0)
    down = lift_slope(4.0, 60, alpha_deg=-4.0)
    assert abs(up - down) < 1e-9 * abs(up)
