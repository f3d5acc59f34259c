"""Blade symmetry: in axial flow the step that stores blade 0's wake alone solves the same
equations as the N-blade step, and the hub vortex stays on the shaft axis."""

from dataclasses import replace

import numpy as np
import pytest

from rotor_gym import Simulation, SolverSettings, get_rotor

# merging and fading after one revolution so that a short run goes through every phase
SMALL = SolverSettings(n_chordwise=1, n_spanwise=5, dpsi_deg=30.0, max_particles_per_ring=2, max_wake_age_revs=2.0,
                       wake_fade_revs=0.5, merge_age_revs=1.0)


def _pair(rotor, settings, height, steps, controls=None):
    """Loads and states of the full and the symmetric step over the same inputs."""
    out = []
    for sym in (False, True):
        sim = Simulation(rotor, 8.0, settings.with_(blade_symmetry=sym), height_over_R=height)
        loads = []
        for n in range(steps):
            if controls is not None:
                sim.set_controls(**controls(n))
            step = sim.step()
            loads.append((step.thrust_n, step.torque_nm))
        out.append((sim, np.array(loads)))
    return out


def _env_like_controls(n):
    """Collective, sink rate and vertical gust changing during the run, as in the environment."""
    return {"collective_deg": 8.0 + 2.0 * np.sin(0.3 * n), "climb_velocity_m_s": -0.2 * (n > 10),
            "freestream_m_s": (0.0, 0.0, 0.3 * np.cos(0.2 * n))}


@pytest.mark.parametrize("rotor_name,height", [("caradonna-tung", 1.0), ("caradonna-tung", None),
                                               ("generic-tail-rotor-4b", 0.8)])
def test_symmetric_step_matches_the_full_step_to_round_off(rotor_name, height):
    rotor = get_rotor(rotor_name)
    (full, lf), (sym, ls) = _pair(rotor, SMALL, height, 40, _env_like_controls)
    assert sym.nw == 1 and full.nw == rotor.n_blades
    assert sym.n_merged > 0 and sym.n_pruned > 0  # merging and the age limit were exercised
    np.testing.assert_allclose(ls, lf, rtol=1e-12, atol=0.0)
    np.testing.assert_allclose(sym.gamma, full.gamma, rtol=1e-11, atol=1e-14)
    assert sym.n_particles == full.n_particles
    # blade 0's stored wake is the full step's blade-0 wake; the copies are its rotations
    mine = full.p_blade == 0
    np.testing.assert_allclose(sym.p_pos, full.p_pos[:, mine], rtol=0.0, atol=1e-12 * rotor.radius_m)
    wake = sym.particles()
    for b in range(rotor.n_blades):
        np.testing.assert_allclose(np.sort(wake["pos"][2, wake["blade"] == b]),
                                   np.sort(full.p_pos[2, full.p_blade == b]), atol=1e-12 * rotor.radius_m)
    pts = np.array([[0.3, 0.2, -0.4], [0.0, 0.0, -1.0], [1.2, -0.5, 0.1]]) * rotor.radius_m
    np.testing.assert_allclose(sym.induced_velocity(pts), full.induced_velocity(pts), rtol=1e-11, atol=1e-12)


def test_defaults_full_and_symmetric_stay_together_through_the_start():
    """At the solver defaults (hub root vortex, 10 deg steps) a round-off difference between
    the two grew x35 per step before the hub vortex was held on the axis: 2e-10 of the
    thrust at step 9, 2e-4 at step 11."""
    (full, lf), (sym, ls) = _pair(get_rotor("caradonna-tung"), SolverSettings(), 1.0, 16)
    np.testing.assert_allclose(ls, lf, rtol=1e-12, atol=0.0)


def test_hub_vortex_stays_on_the_shaft_axis():
    sim = Simulation(get_rotor("caradonna-tung"), 8.0, replace(SMALL, blade_symmetry=False), height_over_R=1.0)
    for _ in range(30):
        sim.step()
    hub = sim.p_span < 0
    assert np.any(hub)
    assert np.all(sim.p_pos[:2, hub] == 0.0)
    assert np.all(sim.wake_nodes[:, :, 0, :2] == 0.0)


def test_flow_across_the_shaft_needs_the_full_step():
    rotor = get_rotor("caradonna-tung")
    with pytest.raises(ValueError, match=r"freestream_m_s=.*blade_symmetry=False"):
        Simulation(rotor, 8.0, SMALL, freestream_m_s=(1.0, 0.0, 0.0))
    sim = Simulation(rotor, 8.0, SMALL)
    with pytest.raises(ValueError, match=r"freestream_m_s"):
        sim.set_controls(freestream_m_s=(0.0, 0.5, 0.0))
    side = Simulation(rotor, 8.0, SMALL.with_(blade_symmetry=False), freestream_m_s=(1.0, 0.0, 0.0))
    assert side.nw == rotor.n_blades
    side.step()
    with pytest.raises(ValueError, match="blade_symmetry"):
        SolverSettings(blade_symmetry="yes")
