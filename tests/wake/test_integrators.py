"""The wake's time integrators (wake/convection.py): their orders on a test ODE, through the
functions the solver's step calls, and that the step wires each node's and particle's
velocity history as the Adams-Bashforth formulas need it."""

import numpy as np
import pytest

from rotor_gym import Simulation, SolverSettings, get_rotor
from rotor_gym.wake.convection import ADAMS_BASHFORTH, INTEGRATORS, adams_bashforth_velocity, pushed_history

OMEGA = 2.0  # the test ODE: points orbiting the z axis, dx/dt = OMEGA e_z x x


def _rate(x):
    return OMEGA * np.stack([-x[1], x[0], np.zeros_like(x[2])])


def _exact(x0, t):
    c, s = np.cos(OMEGA * t), np.sin(OMEGA * t)
    return np.stack([c * x0[0] - s * x0[1], s * x0[0] + c * x0[1], x0[2]])


def _integrate(order, n_steps, t_end=1.0, exact_start=True):
    """x(t_end) from the multistep loop as the solver runs it: the velocity that moves the
    points from adams_bashforth_velocity, the history from pushed_history. exact_start: the
    history starts with the exact past velocities (to measure the scheme's order), else
    empty (every point new, as in the solver)."""
    dt = t_end / n_steps
    x0 = np.array([[1.0, 0.3], [0.0, -0.7], [0.2, 0.5]])  # two points, (3, N)
    h = order - 1
    if exact_start:
        history = np.stack([_rate(_exact(x0, -j * dt)) for j in range(1, h + 1)]) if h else np.zeros((0, 3, 2))
        steps = np.full(2, h)
    else:
        history, steps = np.zeros((h, 3, 2)), np.zeros(2, dtype=int)
    x = x0.copy()
    for _ in range(n_steps):
        u = _rate(x)
        x = x + dt * adams_bashforth_velocity(u, history, steps, order)
        history = pushed_history(u, history, h)
        steps = np.minimum(steps + 1, h)
    return np.max(np.abs(x - _exact(x0, t_end)))


@pytest.mark.parametrize("name", sorted(INTEGRATORS))
def test_each_integrator_has_its_order_on_a_test_ode(name):
    order = INTEGRATORS[name]
    errors = [_integrate(order, n) for n in (40, 80, 160)]
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert rates == pytest.approx([order, order], abs=0.15)


def test_started_from_nothing_ab2_keeps_its_order():
    """Each new element's first step is Euler's: one local error O(dt^2), so AB2 stays
    second order (AB3 falls to second order from such a start)."""
    errors = [_integrate(2, n, exact_start=False) for n in (40, 80, 160)]
    assert np.log2(errors[0] / errors[1]) == pytest.approx(2.0, abs=0.2)
    assert np.log2(errors[1] / errors[2]) == pytest.approx(2.0, abs=0.2)


def test_adams_bashforth_weights_integrate_polynomials_exactly():
    """sum_j c_j = 1 (consistency), and order p integrates t^(p-1) exactly."""
    for p, c in ADAMS_BASHFORTH.items():
        assert sum(c) == pytest.approx(1.0, abs=1e-15)
        # x' = t^(p-1) from t = 0 to dt = 1 using f at t = 0, -1, ..., -(p-1)
        assert sum(cj * (-j) ** (p - 1) for j, cj in enumerate(c)) == pytest.approx(1.0 / p, abs=1e-14)


@pytest.mark.parametrize("integrator", ["ab2", "ab3"])
def test_the_step_moves_every_old_element_by_the_adams_bashforth_formula(integrator):
    """On the solver's own step: between two states, each buffer node and particle that has
    lived through the step moved by dt sum_j c_j u_{n-j}, with u_n the velocity recorded in
    the new state's history and u_{n-1}, ... those of the old state."""
    order = INTEGRATORS[integrator]
    settings = SolverSettings(n_chordwise=1, n_spanwise=4, dpsi_deg=30.0, buffer_rows=3, integrator=integrator)
    sim = Simulation(get_rotor("caradonna-tung"), 8.0, settings, height_over_R=1.5)
    for _ in range(8):
        sim.step()
    old = sim.state
    new, _ = sim.advance(old)
    dt = sim.dt
    c = ADAMS_BASHFORTH[order]
    # particles: no pruning this early, so particle i of the old state is particle i of the new
    n_old = old.p_sigma.shape[0]
    assert n_old > 0 and np.all(new.p_birth[:n_old] == old.p_birth)
    full = old.p_history_steps >= order - 1
    assert np.any(full)
    u_hist = np.concatenate([new.p_u_history[:1, :, :n_old], old.p_u_history[:order - 1]], axis=0)
    moved = sum(cj * u_hist[j] for j, cj in enumerate(c))
    np.testing.assert_allclose((new.p_pos[:, :n_old] - old.p_pos)[:, full], dt * moved[:, full], rtol=1e-12,
                               atol=1e-15)
    # buffer nodes: row r of the old state is row r + 1 of the new (all rows but the newest
    # the old state converted stay: buffer_rows = 3)
    rows = old.wake_nodes.shape[1]
    assert rows >= 2 and new.wake_nodes.shape[1] >= 2
    r = np.arange(min(rows, new.wake_nodes.shape[1] - 1))
    old_steps = np.minimum(old.step_index - old.wake_birth[r], order - 1)
    full_rows = r[old_steps >= order - 1]
    assert full_rows.size
    u_new = new.wake_node_history[0][:, full_rows + 1]
    terms = [u_new] + [old.wake_node_history[j - 1][:, full_rows] for j in range(1, order)]
    moved = sum(cj * terms[j] for j, cj in enumerate(c))
    np.testing.assert_allclose(new.wake_nodes[:, full_rows + 1] - old.wake_nodes[:, full_rows], dt * moved,
                               rtol=1e-12, atol=1e-15)


def test_from_a_fresh_start_the_first_step_is_eulers():
    """Every element is new at the first step, so AB2 moves it as Euler does; from the
    second step on the elements with a history move differently."""
    base = SolverSettings(n_chordwise=1, n_spanwise=4, dpsi_deg=30.0, buffer_rows=3)
    a = Simulation(get_rotor("caradonna-tung"), 8.0, base)
    b = Simulation(get_rotor("caradonna-tung"), 8.0, base.with_(integrator="ab2"))
    a.step()
    b.step()
    assert a.wake_nodes.shape[1] == 1
    np.testing.assert_array_equal(a.wake_nodes, b.wake_nodes)
    a.step()
    b.step()
    np.testing.assert_array_equal(a.wake_nodes[:, 0], b.wake_nodes[:, 0])  # the newest row: Euler in both
    assert not np.array_equal(a.wake_nodes[:, 1], b.wake_nodes[:, 1])


def test_unknown_integrator_is_refused_with_its_name():
    with pytest.raises(ValueError, match="integrator"):
        SolverSettings(integrator="rk4")
