"""The wake's time integrators (wake/convection.py): their orders on a test ODE, through the
functions the solver's step calls, and that the step wires each node's and particle's
velocity history as the Adams-Bashforth and Adams-Moulton formulas need it."""

import numpy as np
import pytest

from rotor_gym import Simulation, SolverSettings, get_rotor
from rotor_gym.wake.convection import (ADAMS_BASHFORTH, ADAMS_MOULTON, INTEGRATORS, PREDICTOR_CORRECTOR,
                                       adams_bashforth_velocity, adams_moulton_velocity, pushed_history)

OMEGA = 2.0  # the test ODE: points orbiting the z axis, dx/dt = OMEGA e_z x x


def _rate(x):
    return OMEGA * np.stack([-x[1], x[0], np.zeros_like(x[2])])


def _exact(x0, t):
    c, s = np.cos(OMEGA * t), np.sin(OMEGA * t)
    return np.stack([c * x0[0] - s * x0[1], s * x0[0] + c * x0[1], x0[2]])


def _integrate(order, n_steps, t_end=1.0, exact_start=True, corrector=False):
    """x(t_end) from the multistep loop as the solver runs it: the velocity that moves the
    points from adams_bashforth_velocity (and, with corrector, then from
    adams_moulton_velocity with the rate at the predicted points: PECE), the history from
    pushed_history. exact_start: the history starts with the exact past velocities (to
    measure the scheme's order), else empty (every point new, as in the solver)."""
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
        x_new = x + dt * adams_bashforth_velocity(u, history, steps, order)
        if corrector:
            x_new = x + dt * adams_moulton_velocity(_rate(x_new), u, history, steps, order)
        x = x_new
        history = pushed_history(u, history, h)
        steps = np.minimum(steps + 1, h)
    return np.max(np.abs(x - _exact(x0, t_end)))


@pytest.mark.parametrize("name", sorted(INTEGRATORS))
def test_each_integrator_has_its_order_on_a_test_ode(name):
    order = INTEGRATORS[name]
    errors = [_integrate(order, n, corrector=name in PREDICTOR_CORRECTOR) for n in (40, 80, 160)]
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert rates == pytest.approx([order, order], abs=0.15)


def test_the_corrector_is_more_accurate_than_its_predictor():
    """PECE with Adams-Moulton 3 has the order of Adams-Bashforth 3 and an error constant
    9 times smaller (1/24 against 3/8)."""
    ab3, abm = _integrate(3, 80), _integrate(3, 80, corrector=True)
    assert abm < ab3 / 4


def test_started_from_nothing_abm_keeps_its_order():
    """A new element's first corrected step is Heun's (the trapezoidal rule, local error
    O(dt^3)), so the predictor-corrector stays third order from an empty history."""
    errors = [_integrate(3, n, exact_start=False, corrector=True) for n in (40, 80, 160)]
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert rates == pytest.approx([3.0, 3.0], abs=0.2)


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


def test_adams_moulton_weights_integrate_polynomials_exactly():
    """The same with f at t = 1 (the predicted point), 0, -1, ...: order p integrates
    t^(p-1) exactly."""
    for p, c in ADAMS_MOULTON.items():
        assert sum(c) == pytest.approx(1.0, abs=1e-15)
        assert sum(cj * (1 - j) ** (p - 1) for j, cj in enumerate(c)) == pytest.approx(1.0 / p, abs=1e-14)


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


def test_the_step_corrects_every_node_with_the_flow_at_the_predicted_wake():
    """On the solver's own step with 'abm': the predictor is the 'ab3' step from the same
    state; each buffer node then moves by dt (5/12 u* + 8/12 u_n - 1/12 u_{n-1}), and each
    trailing-edge node, which has no velocity history, by dt (u* + u_n)/2 (Heun), with u*
    the velocity of the whole predicted flow at its predicted position, here taken from the
    public induced_velocity of the 'ab3' step's state (no row converted yet, so that state
    is the predicted one)."""
    base = SolverSettings(n_chordwise=1, n_spanwise=4, dpsi_deg=30.0, buffer_rows=12)
    abm = Simulation(get_rotor("caradonna-tung"), 8.0, base.with_(integrator="abm"), height_over_R=1.5)
    for _ in range(5):
        abm.step()
    old = abm.state
    assert old.n_particles == 0 and old.wake_nodes.shape[1] == 5
    new, _ = abm.advance(old)
    ab3 = Simulation(get_rotor("caradonna-tung"), 8.0, base.with_(integrator="ab3"), height_over_R=1.5)
    pred, _ = ab3.advance(old)
    ab3.restore(pred)
    u_star = ab3.induced_velocity(pred.wake_nodes.reshape(-1, 3)).reshape(pred.wake_nodes.shape) + pred.freestream
    u_n = new.wake_node_history[0]  # the velocity at old's time; row r of old is row r + 1 of new
    off_axis = np.s_[:, :, 1:]  # the hub node's lateral velocity is held at zero
    c = ADAMS_MOULTON[3]
    expect = c[0] * u_star[:, 1:] + c[1] * u_n[:, 1:] + c[2] * old.wake_node_history[0]
    moved = new.wake_nodes[:, 1:] - old.wake_nodes
    np.testing.assert_allclose(moved[off_axis], abm.dt * expect[off_axis], rtol=1e-9, atol=1e-12)
    te = abm._geometry(old)["ring_nodes"][:abm.nw, -1]  # where the newest row's nodes left from
    heun = 0.5 * (u_star[:, 0] + u_n[:, 0])
    np.testing.assert_allclose((new.wake_nodes[:, 0] - te)[:, 1:], abm.dt * heun[:, 1:], rtol=1e-9, atol=1e-12)
    assert not np.allclose(moved, abm.dt * u_n[:, 1:], rtol=1e-3)  # and it is not the Euler step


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
