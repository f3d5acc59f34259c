"""Particle cores grown with wake age by the filaments' law (wake/cores.py, physics.md
sec. 2), on the solver's own sources."""

import numpy as np
import pytest

from rotor_gym import Simulation, SolverSettings, get_rotor
from rotor_gym.kernels.segments import LAMB_OSEEN_ALPHA
from rotor_gym.wake.cores import NU_AIR_M2_S, grown_core, grown_particle_core_squared


def test_a_particle_grows_as_the_filament_it_stands_for():
    """A particle for a filament piece of length l and circulation G (alpha = G l, sigma =
    overlap l) grows its core as that filament does."""
    overlap, length, gamma, t = 1.5, 0.02, 1.7, 0.3
    alpha = np.array([[gamma * length * 0.6], [gamma * length * 0.8], [0.0]])
    sigma = np.array([overlap * length])
    got = grown_particle_core_squared(sigma, alpha, np.array([t]), overlap, 1e-4)
    assert got[0] == pytest.approx(float(grown_core(sigma[0], t, gamma, 1e-4)) ** 2, rel=1e-13)


def test_the_solver_s_particle_cores_grow_with_their_age():
    """With core_growth on in the vorton wake and no eddy viscosity (a1 = 0), every
    particle's core as a source of the step is sigma^2 + 4 alpha nu (its age), alpha =
    1.25643 (Lamb-Oseen); without growth it is its spacing core."""
    base = SolverSettings(n_chordwise=1, n_spanwise=4, dpsi_deg=30.0, buffer_rows=2, core_growth=False)
    sim = Simulation(get_rotor("caradonna-tung"), 8.0, base.with_(core_growth=True, core_growth_a1=0.0))
    plain = Simulation(get_rotor("caradonna-tung"), 8.0, base)
    for _ in range(20):
        sim.step()
    st = sim.state
    n = st.n_particles
    assert n > 0
    age = (st.step_index - st.p_birth) * sim.dt
    expected = st.p_sigma**2 + 4.0 * LAMB_OSEEN_ALPHA * NU_AIR_M2_S * age
    np.testing.assert_allclose(sim.sources(st).particle_sigma2[:n], expected, rtol=1e-13)
    assert np.all(sim.sources(st).particle_sigma2[:n] > st.p_sigma**2)
    plain.restore(st)
    np.testing.assert_array_equal(plain.sources(st).particle_sigma2[:n], st.p_sigma**2)
    # particle_cores(): the same cores, every blade's, in the order of particles()
    copies = sim.particles()["sigma"].shape[0] // n
    np.testing.assert_allclose(sim.particle_cores(), np.sqrt(np.tile(expected, copies)), rtol=1e-13)
    np.testing.assert_array_equal(plain.particle_cores(), plain.particles()["sigma"])
