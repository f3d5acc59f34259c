"""The prescribed (Landgrebe) hover wake: its closed-form geometry, the convergence of the
thrust loop and of the discretisation, and the compare command's closed forms."""

import json
import math

import numpy as np
import pytest

from rotor_gym import SolverSettings, get_rotor
from rotor_gym.cli import main
from rotor_gym.solver.prescribed import TIP_CONTRACTION, LandgrebeWake, prescribed_wake_hover
from rotor_gym.theory.momentum import uniform_inflow_thrust_coefficient

CT = get_rotor("caradonna-tung")


def test_landgrebe_geometry_is_the_published_closed_form():
    w = LandgrebeWake(CT=0.0046, solidity=0.1061, twist_deg=-8.0, n_blades=2)
    psi_b = math.pi
    assert w.k1 == pytest.approx(-0.25 * (0.0046 / 0.1061 - 0.008))
    assert w.k2 == pytest.approx(-(1.41 - 0.1128) * math.sqrt(0.0023))
    assert w.decay == pytest.approx(0.145 + 27 * 0.0046)
    psi = np.array([0.0, psi_b - 1e-9, psi_b + 1e-9, 40.0])
    r, z = w.tip(psi)
    assert r[0] == pytest.approx(1.0) and r[-1] == pytest.approx(TIP_CONTRACTION, abs=1e-3)
    assert z[0] == 0.0 and z[1] == pytest.approx(z[2], abs=1e-9)  # continuous at the first passage
    assert (z[3] - z[2]) / (40.0 - psi_b) == pytest.approx(w.k2, rel=1e-6)
    # the sheet: its outer edge descends at k11 then k21, its inner edge (negative twist) at k20 after pi/2
    rs, zs = w.sheet(np.array([4.0, 32.0]), 1.0)
    assert zs[1] - zs[0] == pytest.approx(w.k21 * 28.0)
    assert w.k20 < 0.0
    r0, z0 = w.sheet(np.array([1.0, 3.0]), 0.0)
    assert np.all(r0 == 0.0) and z0[0] == 0.0 and z0[1] == pytest.approx(w.k20 * (3.0 - math.pi / 2))
    assert rs[0] == pytest.approx(w.tip(np.array([4.0]))[0][0])  # the sheet contracts with the tip vortex


@pytest.mark.parametrize("collective", [5.0, 8.0, 12.0])
def test_thrust_loop_converges_within_ten_iterations(collective):
    r = prescribed_wake_hover(CT, collective)
    assert r.converged and r.iterations <= 10
    assert abs(r.CT_iterations[-1] / r.CT_iterations[-2] - 1.0) <= 1e-3
    assert r.CT > 0.0 and 0.0 < r.FM < 1.5


def test_the_loop_reaches_the_same_thrust_from_another_start():
    a = prescribed_wake_hover(CT, 8.0, tolerance=1e-6, max_iterations=30)
    b = prescribed_wake_hover(CT, 8.0, tolerance=1e-6, max_iterations=30, ct_start=2.0 * a.CT)
    assert a.converged and b.converged
    assert b.CT == pytest.approx(a.CT, rel=1e-5)


def test_thrust_is_converged_in_wake_length_and_step():
    base = prescribed_wake_hover(CT, 8.0).CT
    assert prescribed_wake_hover(CT, 8.0, wake_revolutions=40.0).CT == pytest.approx(base, rel=2e-3)
    assert prescribed_wake_hover(CT, 8.0, SolverSettings(dpsi_deg=5.0)).CT == pytest.approx(base, rel=5e-3)


def test_the_blade_lattice_converges_in_its_strips_under_one_fixed_wake():
    """A rigid wake (every trailer on the tip vortex's law, one geometry: no iteration) does
    not change shape with the strips, so refining them refines only the lattice and its
    wake's quadrature: C_T converges, each doubling changing it less than the one before."""
    ct = [prescribed_wake_hover(CT, 8.0, SolverSettings(n_spanwise=n), wake_revolutions=10.0, max_iterations=1,
                                ct_start=0.005, sheet="tip").CT for n in (12, 24, 48)]
    assert abs(ct[2] - ct[1]) < abs(ct[1] - ct[0])
    assert abs(ct[2] / ct[1] - 1.0) < 0.01


def test_the_rigid_sheet_follows_the_tip_vortex():
    from rotor_gym.solver.prescribed import _wake_nodes
    from rotor_gym.solver.uvlm import Simulation

    sim = Simulation(CT, 8.0, SolverSettings(n_spanwise=6, blade_symmetry=False, free_wake=False))
    geo = sim.blade_geometry(azimuth_rad=0.0)
    wake = LandgrebeWake(0.005, CT.solidity, CT.twist_deg, sim.nb)
    psi = np.linspace(0.0, 4.0 * math.pi, 9)
    nodes = _wake_nodes(sim, geo, wake, psi, "tip")
    te = geo["ring_nodes"][0, -1]
    r_tip, z_tip = wake.tip(psi)
    r0 = np.hypot(te[:, 0], te[:, 1])
    for j in range(te.shape[0]):
        assert np.allclose(np.hypot(nodes[0, :, j, 0], nodes[0, :, j, 1]), r0[j] * r_tip, rtol=1e-12)
        assert np.allclose(nodes[0, :, j, 2] - te[j, 2], sim.R * z_tip, atol=1e-12)
    with pytest.raises(ValueError, match="sheet"):
        prescribed_wake_hover(CT, 8.0, sheet="rigid")


def test_thrust_rises_with_collective_and_bad_input_is_named():
    cts = [prescribed_wake_hover(CT, c).CT for c in (5.0, 8.0, 12.0)]
    assert cts[0] < cts[1] < cts[2]
    with pytest.raises(ValueError, match="wake_revolutions"):
        prescribed_wake_hover(CT, 8.0, wake_revolutions=0.1)
    with pytest.raises(ValueError, match="collective_deg"):
        prescribed_wake_hover(CT, -3.0)


def test_uniform_inflow_thrust_solves_its_defining_equation():
    sigma, a = 0.1061, 2 * math.pi
    for theta in (math.radians(2.0), math.radians(8.0), math.radians(12.0)):
        ct = uniform_inflow_thrust_coefficient(sigma, theta, a)
        assert ct == pytest.approx(0.5 * sigma * a * (theta / 3.0 - 0.5 * math.sqrt(ct / 2.0)), rel=1e-12)
    assert uniform_inflow_thrust_coefficient(sigma, -0.1) == pytest.approx(-uniform_inflow_thrust_coefficient(sigma, 0.1))


def test_hover_prescribed_and_compare_commands(capsys):
    assert main(["hover", "--wake", "prescribed", "--collective", "8", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["converged"] and d["CT"] > 0.0 and len(d["CT_iterations"]) == d["iterations"] + 1
    assert main(["hover", "--wake", "prescribed", "--height", "1.0"]) == 2
    assert "--height" in capsys.readouterr().err
    assert main(["compare", "--models", "momentum,bemt,prescribed", "--collectives", "0,8", "--json",
                 "--no-progress"]) == 0
    t = json.loads(capsys.readouterr().out)
    assert t["models"]["momentum"][0] == 0.0 and t["models"]["prescribed"][0] is None  # no thrust at 0 deg
    assert t["models"]["bemt"][1] < t["models"]["momentum"][1]  # tip loss lowers the thrust
    assert main(["compare", "--models", "free-wake"]) == 2


def test_compare_in_ground_effect(capsys):
    """Cheeseman-Bennett's closed form beside the vorton wake with its images: the ground
    raises the thrust at fixed collective (a coarse, short run)."""
    args = ["compare", "--models", "bemt,vorton", "--collectives", "8", "--heights", "0.75,2", "--revolutions", "1.5",
            "--dpsi", "30", "--n-spanwise", "4", "--n-chordwise", "1", "--json", "--no-progress"]
    assert main(args) == 0
    ge = json.loads(capsys.readouterr().out)["ground_effect"]
    for h, r in zip(ge["heights"], ge["cheeseman_bennett"]):
        assert r == pytest.approx(1.0 / (1.0 - (1.0 / (4.0 * h)) ** 2))
    assert ge["vorton"][0][0] > ge["vorton"][0][1] > 1.0
    assert main(["compare", "--models", "bemt", "--heights", "0.2"]) == 2
    assert "z/R" in capsys.readouterr().err
