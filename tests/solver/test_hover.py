"""Hover and climb physics on a cheap discretisation (the defaults are checked in
tests/validation, marked slow)."""


import numpy as np
import pytest

from rotor_gym import Simulation, SolverSettings, get_rotor
from rotor_gym.theory import ideal_power_coefficient, profile_power_coefficient

CHEAP = SolverSettings(n_spanwise=6, n_chordwise=2, dpsi_deg=20.0)
ROTOR = get_rotor("caradonna-tung")


@pytest.fixture(scope="module")
def hover():
    sim = Simulation(ROTOR, 8.0, CHEAP)
    return sim, sim.run(5.0)


def test_figure_of_merit_below_one_and_power_above_momentum_ideal(hover):
    _, res = hover
    assert 0.0 < res.FM < 1.0
    assert res.CP > ideal_power_coefficient(res.CT)
    assert res.CT > 0.0


def test_hover_wake_leaves_downwards(hover):
    """With the hub-vortex root model no wake rises through the hub (validation.md)."""
    sim, _ = hover
    assert np.max(sim.p_pos[2]) < 0.05 * sim.R
    assert np.mean(sim.p_pos[2]) < -0.3 * sim.R


def test_profile_drag_adds_the_closed_form_profile_power():
    """C_P0 = sigma c_d0 / 8 (1 - r0^4) for a uniform c_d0 on blades from r0 to R."""
    cd0 = 0.011
    runs = {}
    for c in (0.0, cd0):
        sim = Simulation(ROTOR, 8.0, CHEAP.with_(profile_drag_cd0=c))
        runs[c] = sim.run(2.0)
    added = runs[cd0].CP - runs[0.0].CP
    expected = profile_power_coefficient(ROTOR.solidity, cd0) * (1 - ROTOR.root_cutout_r_over_R**4)
    assert abs(added / expected - 1.0) < 1e-9
    assert runs[cd0].CT == runs[0.0].CT  # profile drag does not feed back on the wake


def test_thrust_falls_as_climb_rate_rises_at_fixed_collective():
    """validation.md: at fixed collective C_T falls as V_c/(Omega R) rises."""
    cts = []
    for ratio in (0.0, 0.03, 0.06):
        sim = Simulation(ROTOR, 8.0, CHEAP, climb_velocity_m_s=ratio * ROTOR.tip_speed_m_s)
        cts.append(sim.run(4.0).CT)
    assert cts[0] > cts[1] > cts[2] > 0.0


def test_thrust_rises_with_collective():
    cts = [Simulation(ROTOR, c, CHEAP).run(3.0).CT for c in (4.0, 8.0, 12.0)]
    assert cts[0] < cts[1] < cts[2]


def test_the_rolled_up_tip_vortex_carries_the_peak_circulation_and_contracts_as_it_descends(hover):
    """The centroid path of the vorticity trailed outboard of the bound circulation's peak:
    its circulation at the trailing edge is the peak's (Betz: the tip vortex collects the
    trailers from the peak outward, which sum to it), it leaves between the peak strip's
    outboard edge and the tip, and over the first blade passage it moves down and in."""
    from rotor_gym.solver.result import tip_vortex_centroid_path

    sim, _ = hover
    c = tip_vortex_centroid_path(sim)
    te = sim.gamma[0, -1]
    k = int(np.argmax(np.abs(te)))
    assert c["peak_strip"] == k and np.all(np.diff(np.abs(te[k:])) < 0.0)  # falls monotonically to the tip
    assert c["circulation"][0] == pytest.approx(te[k], rel=1e-12)
    edge = sim.blade_geometry()["ring_nodes"][0, -1, sim.n_hub + k + 1]
    age, r, z = (np.asarray(c[key]) for key in ("wake_age_deg", "r_over_R", "z_over_R"))
    assert age[0] == 0.0 and np.hypot(edge[0], edge[1]) / sim.R < r[0] < 1.0
    early, passage = (age > 60) & (age < 120), (age > 150) & (age < 200)
    assert 0.0 < z[early].mean() < z[passage].mean()
    assert r[passage].mean() < r[early].mean() < r[0]
