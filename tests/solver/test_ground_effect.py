"""Ground effect by images (physics.md sec. 5, 9) on a cheap discretisation."""

import numpy as np
import pytest

from rotor_gym import Simulation, SolverSettings, get_rotor
from rotor_gym.studies import ground_effect_sweep
from rotor_gym.theory import cheeseman_bennett_power_ratio, hayden_power_ratio

CHEAP = SolverSettings(n_spanwise=6, n_chordwise=2, dpsi_deg=20.0)
ROTOR = get_rotor("caradonna-tung")


def test_no_flow_through_the_ground_from_the_whole_vortex_system():
    """Bound rings, buffer rings, closing filaments, particles and all their images."""
    sim = Simulation(ROTOR, 8.0, CHEAP, height_over_R=0.6)
    for _ in range(40):
        sim.step()
    assert sim.n_particles > 100
    rng = np.random.default_rng(0)
    pts = np.column_stack([rng.uniform(-2, 2, size=(400, 2)) * sim.R, np.zeros(400)])
    u = sim.induced_velocity(pts)
    scale = np.max(np.linalg.norm(u, axis=1))
    assert scale > 0.1
    assert np.max(np.abs(u[:, 2])) < 1e-10 * scale


@pytest.mark.parametrize("height", [0.0, -1.0, float("nan")])
def test_bad_height_is_rejected(height):
    with pytest.raises(ValueError, match="height_over_R"):
        Simulation(ROTOR, 8.0, CHEAP, height_over_R=height)


def test_blades_that_would_reach_the_ground_are_rejected():
    import dataclasses

    drooped = dataclasses.replace(ROTOR, precone_deg=-10.0)  # tips 0.17 R below the hub
    with pytest.raises(ValueError, match="at or below the ground"):
        Simulation(drooped, 8.0, CHEAP, height_over_R=0.1)


def test_unreachable_thrust_target_reports_no_convergence():
    res = Simulation(ROTOR, 8.0, CHEAP).run(4.0, thrust_coefficient=0.04)
    assert res.trim_converged is False
    assert res.CT < 0.04


def test_thrust_rises_near_the_ground_at_fixed_collective():
    sweep = ground_effect_sweep(ROTOR, [0.5, 1.0, 3.0], collective_deg=8.0, settings=CHEAP, revolutions=5.0)
    ratios = [r["T_IGE_over_T_OGE"] for r in sweep["heights"]]
    assert ratios[0] > ratios[1] > ratios[2]
    assert abs(ratios[2] - 1.0) < 0.03
    for r in sweep["heights"]:
        assert r["max_particle_speed_over_tip"] < 1.0


def test_trimmed_power_ratio_falls_towards_the_ground():
    ct = 0.0045
    sweep = ground_effect_sweep(ROTOR, [0.75, 2.0], thrust_coefficient=ct, settings=CHEAP, revolutions=8.0)
    p = [r["P_IGE_over_P_OGE"] for r in sweep["heights"]]
    assert p[0] < p[1] < 1.02
    # the empirical curves (0.79 Hayden, 0.89 Cheeseman-Bennett at 0.75 R) bracket the
    # physics loosely: within 0.1 of their band, from below as from above
    lo, hi = sorted((cheeseman_bennett_power_ratio(0.75), hayden_power_ratio(0.75)))
    assert lo - 0.1 < p[0] < hi + 0.1


def test_the_sweep_gives_the_same_numbers_in_worker_processes():
    """jobs=2 runs the heights in spawned processes of one thread each: every run is
    deterministic and independent, so the sweep is the same to the last bit."""
    tiny = SolverSettings(n_spanwise=4, n_chordwise=1, dpsi_deg=30.0)
    kw = dict(collective_deg=8.0, settings=tiny, revolutions=1.5, average_revolutions=0.5)
    one = ground_effect_sweep(ROTOR, [1.0, 2.0], **kw)
    two = ground_effect_sweep(ROTOR, [1.0, 2.0], jobs=2, **kw)

    def numbers(sweep):
        rows = [{k: v for k, v in r.items() if k != "wall_time_s"} for r in sweep["heights"]]
        return rows, sweep["oge"]["CT"], sweep["oge"]["CP"]

    assert numbers(one) == numbers(two)
    assert one["average_revolutions"] == 0.5


def test_the_trim_is_judged_on_the_window_the_figures_average():
    """A last revolution that happens to lie within 1 % of the target does not make a
    converged trim when the mean over the averaging window is off (and the other way)."""
    from rotor_gym.solver.trim import ThrustTrim

    n = 36
    target = 0.0046
    off = [target * 1.04] * (4 * n) + [target * 1.0] * n  # 4 revolutions 4 % high, the last on target
    trim = ThrustTrim(target, ROTOR.solidity, 2, n, window_steps=5 * n)
    assert not trim.converged(off)
    assert ThrustTrim(target, ROTOR.solidity, 2, n).converged(off)  # one revolution's window
    # revolution means scattering +2 / -1.5 % about the target: on target over five, not over the last
    scatter = [target * (1.02 if (k // n) % 2 else 0.985) for k in range(5 * n)]
    assert trim.converged(scatter) and not ThrustTrim(target, ROTOR.solidity, 2, n).converged(scatter)
