"""The single-precision particle kernel against double precision, on the solver's own step."""

import numpy as np
import pytest

from rotor_gym import Simulation, SolverSettings, get_rotor


@pytest.mark.parametrize("height", [None, 1.0])
def test_float32_particle_kernel_keeps_the_loads_within_1e5(height):
    """From the same developed wake (about 1 000 particles), a revolution (12 steps) with
    the float32 particle kernel gives thrust and torque within 1e-5 of float64 at every
    step (the requirement is 1e-3; measured: below 1e-6 over four revolutions), and the
    particles move by a tiny fraction of their cores."""
    settings = SolverSettings(n_chordwise=1, n_spanwise=5, dpsi_deg=30.0, max_particles_per_ring=2,
                              max_wake_age_revs=4.0, wake_fade_revs=0.5)
    sim = Simulation(get_rotor("caradonna-tung"), 8.0, settings, height_over_R=height)
    sim.run(5.0)
    assert sim.n_particles > 500
    state = sim.snapshot()
    out = {}
    for precision in ("float64", "float32"):
        sim.restore(state)
        sim.settings = settings.with_(particle_precision=precision)
        loads = [sim.step() for _ in range(12)]
        out[precision] = (np.array([(x.thrust_n, x.torque_nm) for x in loads]), sim.p_pos.copy(), sim.p_alpha.copy())
    l64, p64, a64 = out["float64"]
    l32, p32, a32 = out["float32"]
    np.testing.assert_allclose(l32, l64, rtol=1e-5)
    assert not np.array_equal(p32, p64)  # the float32 path really ran
    assert np.max(np.abs(p32 - p64)) < 1e-4 * np.min(sim.p_sigma)
    assert np.max(np.abs(a32 - a64)) < 1e-4 * np.max(np.abs(a64))


def test_precision_is_validated():
    with pytest.raises(ValueError, match="particle_precision"):
        SolverSettings(particle_precision="float16")
