"""The panel wake (SolverSettings.wake_model = 'panel'): the free vortex-ring wake of Katz &
Plotkin over the whole wake age, with no particles."""

import numpy as np
import pytest

from rotor_gym import Simulation, SolverSettings, get_rotor
from rotor_gym.wake.cores import NU_AIR_M2_S, grown_core

from .test_fixed_wing import lift_slope

CHEAP = SolverSettings(n_chordwise=1, n_spanwise=4, dpsi_deg=30.0, wake_model="panel", max_wake_age_revs=1.0,
                       wake_fade_revs=0.5)


def test_a_fixed_wing_with_the_panel_wake_has_the_vortex_lattice_lift_slope():
    """The steady vortex-lattice lift slope of a flat rectangular wing of aspect ratio 4,
    3.65 /rad (the module test_fixed_wing.py), with the panel wake and its growing core."""
    assert abs(lift_slope(4.0, 80, buffer_rows=None, wake_model="panel") / 3.65 - 1.0) < 0.02


def test_the_panel_wake_keeps_rings_up_to_its_age_and_no_particles():
    sim = Simulation(get_rotor("caradonna-tung"), 8.0, CHEAP, height_over_R=1.5)
    n_rev = sim.steps_per_revolution
    for _ in range(3 * n_rev):
        sim.step()
    assert sim.n_particles == 0
    assert sim.wake_nodes.shape[1] == n_rev  # one revolution of rows, the older ones dropped
    ages = sim.step_index - sim.wake_birth
    assert ages.min() == 1 and ages.max() == n_rev
    # the oldest half revolution fades as a source: its rings are weaker than they were shed
    segs = sim._wake_segments(sim.state, sim.blade_geometry()["ring_nodes"][:1, -1])
    plain = sim.settings.with_(wake_fade_revs=0.0)
    unfaded = Simulation(get_rotor("caradonna-tung"), 8.0, plain, height_over_R=1.5)
    unfaded.restore(sim.snapshot())
    segs0 = unfaded._wake_segments(unfaded.state, unfaded.blade_geometry()["ring_nodes"][:1, -1])
    assert np.all(np.isfinite(segs[2])) and np.sum(np.abs(segs[2])) < np.sum(np.abs(segs0[2]))
    # the cores grow with age: the trailing edge's spanwise segments keep the bound core (not
    # the wake's initial core of 0.05 c), the oldest row's are the wake's core grown by
    # Squire's law with the segment's own circulation
    rc, g = segs[3], segs[2]
    nsw = sim.nsw
    assert sim.wake_core_m == pytest.approx(0.05 * 0.1905) and sim.ring_core_m != sim.wake_core_m
    assert np.all(rc[:nsw] == sim.ring_core_m)
    oldest = slice(n_rev * nsw, (n_rev + 1) * nsw)  # spanwise segments of the last node row
    expected = grown_core(sim.wake_core_m, n_rev * sim.dt, g[oldest], sim.settings.core_growth_a1)
    np.testing.assert_allclose(rc[oldest], expected, rtol=1e-14)
    assert np.all(rc[oldest] > sim.wake_core_m)


def test_core_growth_without_eddy_viscosity_is_the_lamb_oseen_vortex():
    """a1 = 0 is the laminar Lamb-Oseen vortex, v = Gamma/(2 pi r) (1 - exp(-r^2/(4 nu t))):
    its swirl peaks at the grown core radius."""
    t, gamma = 2.5, 1.7
    rc = float(grown_core(0.0, t, gamma, 0.0))
    r = rc * np.array([1.0 - 1e-4, 1.0, 1.0 + 1e-4])
    v = gamma / (2 * np.pi * r) * (1.0 - np.exp(-r**2 / (4.0 * NU_AIR_M2_S * t)))
    assert v[1] > v[0] and v[1] > v[2]
    # the eddy viscosity delta = 1 + a1 Gamma / nu multiplies the growth of r_c^2
    r0 = 1e-3
    grown = float(grown_core(r0, t, gamma, 1e-4)) ** 2 - r0**2
    laminar = float(grown_core(r0, t, gamma, 0.0)) ** 2 - r0**2
    assert grown / laminar == pytest.approx(1.0 + 1e-4 * gamma / NU_AIR_M2_S, rel=1e-12)


def test_panel_wake_core_settings_are_checked_and_resolved():
    assert SolverSettings(wake_model="panel").resolved_core_growth()
    assert SolverSettings().resolved_core_growth()  # the vorton wake grows its cores by default
    assert not SolverSettings(core_growth=None).resolved_core_growth()  # None: only the panel wake's
    assert SolverSettings(wake_model="panel", core_growth=None).resolved_core_growth()
    assert not SolverSettings(wake_model="panel", core_growth=False).resolved_core_growth()
    assert SolverSettings(core_growth=True).resolved_core_growth()
    assert SolverSettings(wake_model="panel", max_wake_age_revs=2.0, dpsi_deg=10.0).resolved_buffer_rows() == 72
    with pytest.raises(ValueError, match="wake_model"):
        SolverSettings(wake_model="rings")
    with pytest.raises(ValueError, match="wake_core_over_chord"):
        SolverSettings(wake_core_over_chord=0.0)
    with pytest.raises(ValueError, match="core_growth_a1"):
        SolverSettings(core_growth_a1=-1e-4)
    with pytest.raises(ValueError, match="core_growth"):
        SolverSettings(core_growth="yes")
    sim = Simulation(get_rotor("caradonna-tung"), 8.0, SolverSettings(wake_core_over_chord=0.05))
    assert sim.wake_core_m == pytest.approx(0.05 * 0.1905)  # the Caradonna-Tung chord


def test_the_panel_and_vorton_wakes_carry_the_same_near_wake():
    """Within the vorton wake's buffer both wakes are the same rings: after three steps
    their buffer nodes agree to round-off when both use the same, ungrown, filament core."""
    base = SolverSettings(n_chordwise=1, n_spanwise=4, dpsi_deg=30.0, buffer_rows=3, core_growth=False)
    vorton = Simulation(get_rotor("caradonna-tung"), 8.0, base)
    panel = Simulation(get_rotor("caradonna-tung"), 8.0, base.with_(wake_model="panel", buffer_rows=None))
    for _ in range(3):
        vorton.step()
        panel.step()
    assert panel.wake_nodes.shape == vorton.wake_nodes.shape and vorton.n_particles == 0
    np.testing.assert_allclose(panel.wake_nodes, vorton.wake_nodes, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(panel.wake_gamma, vorton.wake_gamma)
