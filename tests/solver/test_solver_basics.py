"""Solver contracts: input validation, divergence detection, state round trips."""

import copy
import pickle

import numpy as np
import pytest

from rotor_gym import Simulation, SolverDivergenceError, SolverSettings, get_rotor

CHEAP = SolverSettings(n_spanwise=4, n_chordwise=1, dpsi_deg=30.0)


@pytest.mark.parametrize("value", [30.5, -31.0, float("nan"), float("inf")])
def test_collective_outside_limits_is_rejected(value):
    with pytest.raises(ValueError, match="collective_deg"):
        Simulation(get_rotor("caradonna-tung"), value, CHEAP)


@pytest.mark.parametrize("field,value", [("n_spanwise", 0), ("n_chordwise", 0), ("dpsi_deg", 0.0),
                                         ("dpsi_deg", float("nan")), ("particle_overlap", -1.0),
                                         ("stretching", "sideways"), ("relaxation", 2.0)])
def test_bad_settings_name_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        SolverSettings(**{field: value})


def test_fixed_surface_needs_a_time_step():
    from rotor_gym import FixedWing

    with pytest.raises(ValueError, match="dt_s"):
        Simulation(FixedWing(span_m=4, chord_m=1), 2.0)


def _with_a_nan_strength(steps):
    """A CHEAP simulation after `steps` steps with one particle's strength made NaN."""
    sim = Simulation(get_rotor("caradonna-tung"), 8.0, CHEAP)
    for _ in range(steps):
        sim.step()
    alpha = sim.p_alpha.copy()
    alpha[0, 0] = np.nan
    sim.restore(sim.state.replace(p_alpha=alpha))
    return sim


def test_non_finite_state_raises_divergence_error_naming_the_step():
    sim = _with_a_nan_strength(5)
    with pytest.raises(SolverDivergenceError, match="step 5") as info:
        sim.step()
    assert info.value.step == 5


def test_runaway_wake_velocity_raises_divergence_error():
    sim = Simulation(get_rotor("caradonna-tung"), 8.0, CHEAP.with_(max_speed_over_tip=1.0))
    for _ in range(4):
        sim.step()
    assert sim.n_particles > 0
    sim.restore(sim.state.replace(p_alpha=sim.p_alpha * 1e6))  # an absurd wake, far beyond any tip speed
    with pytest.raises(SolverDivergenceError, match="wake velocity"):
        for _ in range(3):
            sim.step()


def test_snapshot_restore_and_pickle_reproduce_the_trajectory_exactly():
    sim = Simulation(get_rotor("caradonna-tung"), 8.0, CHEAP)
    for _ in range(8):
        sim.step()
    state = sim.snapshot()
    clone = pickle.loads(pickle.dumps(sim))
    a = [sim.step().thrust_n for _ in range(5)]
    b = [clone.step().thrust_n for _ in range(5)]
    sim.restore(state)
    c = [sim.step().thrust_n for _ in range(5)]
    assert a == b == c


def test_translate_moves_hub_and_wake_rigidly_and_refuses_the_ground():
    sim = Simulation(get_rotor("caradonna-tung"), 8.0, CHEAP, height_over_R=2.0)
    for _ in range(8):
        sim.step()
    before = sim.snapshot()
    sim.translate(0.25)
    assert sim.hub_z == pytest.approx(before.hub_z + 0.25)
    np.testing.assert_allclose(sim.p_pos[2], before.p_pos[2] + 0.25)
    np.testing.assert_allclose(sim.p_pos[:2], before.p_pos[:2])
    np.testing.assert_allclose(sim.wake_nodes[..., 2], before.wake_nodes[..., 2] + 0.25)
    with pytest.raises(ValueError, match="ground"):
        sim.translate(-2.0 * sim.R - 0.25)
    assert sim.hub_z == pytest.approx(before.hub_z + 0.25)  # a refused move changes nothing
    sim.translate(0.1, with_wake=False)
    np.testing.assert_allclose(sim.p_pos[2], before.p_pos[2] + 0.25)


def _states_equal(a, b) -> bool:
    """Whether two SolverStates hold the same bits in every field."""
    from rotor_gym.solver.state import SolverState

    for k in SolverState.names():
        x, y = getattr(a, k), getattr(b, k)
        if isinstance(x, np.ndarray):
            if not (x.shape == y.shape and x.dtype == y.dtype and np.array_equal(x, y)):
                return False
        elif not _equal(x, y):
            return False
    return True


def test_the_step_changes_the_state_and_nothing_else():
    """step() replaces sim.state and fills caches; every other attribute is configuration
    (the particle sum's thread balance is timing: no result depends on it, as
    test_a_step_on_two_threads_gives_the_bits_of_one checks)."""
    caches = {"_lattice_cache", "_influence_key", "_influence_lu", "clock", "_particle_balance"}
    sim = Simulation(get_rotor("caradonna-tung"), 8.0, CHEAP, height_over_R=1.5)
    for _ in range(14):
        sim.step()
    before = {k: copy.deepcopy(v) for k, v in sim.__dict__.items()}
    sim.set_controls(collective_deg=9.0, climb_velocity_m_s=-0.5, freestream_m_s=(0.0, 0.0, 0.1))
    sim.step()
    changed = set()
    for k, v in sim.__dict__.items():
        old = before.get(k)
        same = (isinstance(v, np.ndarray) and isinstance(old, np.ndarray) and v.shape == old.shape
                and np.array_equal(v, old)) or (not isinstance(v, np.ndarray) and _equal(v, old))
        if not same:
            changed.add(k)
    assert changed - caches == {"state"}
    assert not np.array_equal(sim.p_pos, before["state"].p_pos)
    with pytest.raises(ValueError, match="SolverState"):
        sim.restore({"p_pos": sim.p_pos})


def test_advance_is_a_function_of_the_state():
    """advance(state) leaves its argument as it was, and the same state gives the same
    next state and loads to the last bit, in ground effect with particles and merging."""
    from dataclasses import FrozenInstanceError

    sim = Simulation(get_rotor("caradonna-tung"), 8.0, CHEAP.with_(merge_age_revs=0.5, max_wake_age_revs=1.5),
                     height_over_R=1.0)
    for _ in range(30):
        sim.step()
    assert sim.n_particles > 0 and sim.n_merged > 0
    st = sim.state
    kept = st.copy()
    first, loads1 = sim.advance(st)
    assert _states_equal(st, kept)  # nothing written into the argument
    second, loads2 = sim.advance(st)
    assert _states_equal(first, second) and loads1.CT == loads2.CT and loads1.torque_nm == loads2.torque_nm
    assert first.step_index == st.step_index + 1 and not _states_equal(first, st)
    with pytest.raises(FrozenInstanceError):
        st.hub_z = 0.0
    with pytest.raises(AttributeError):
        sim.hub_z = 0.0  # the state's fields read as attributes, and are not written that way


def _equal(a, b):
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and a.shape == b.shape and np.array_equal(a, b)
    if isinstance(a, tuple) and isinstance(b, tuple):  # named tuples of arrays among them
        return type(a) is type(b) and len(a) == len(b) and all(_equal(x, y) for x, y in zip(a, b))
    try:
        return bool(a == b)
    except (ValueError, TypeError):
        return False


def test_the_loads_are_means_over_the_averaging_window():
    sim = Simulation(get_rotor("caradonna-tung"), 8.0, SolverSettings(n_spanwise=4, n_chordwise=1, dpsi_deg=30.0))
    res = sim.run(3.0, average_revolutions=2.0)
    n = sim.steps_per_revolution
    assert res.average_revolutions == 2.0
    assert res.CT == pytest.approx(np.mean(res.CT_history[-2 * n:]), rel=1e-14)
    assert res.CQ == pytest.approx(np.mean(res.CQ_history[-2 * n:]), rel=1e-14)
    last = np.asarray(res.CT_history[-n:])
    assert res.CT_last_rev_variation == pytest.approx((last.max() - last.min()) / last.mean(), rel=1e-14)
    with pytest.raises(ValueError, match="average_revolutions"):
        sim.run(1.0, average_revolutions=2.0)


def test_a_step_on_two_threads_gives_the_bits_of_one(monkeypatch):
    """The step begins the particle sum on a second thread and goes on with the filaments,
    the solve and the loads (kernels/_jit.py, start_blocks): the trajectory is the one a
    single thread computes, to the bit, and the second thread was used."""
    from rotor_gym.fidelity import preset
    from rotor_gym.kernels import _jit

    monkeypatch.setattr(_jit, "_threads", None)
    runs = {}
    for threads in (1, 2):
        _jit.set_threads(threads)
        sim = Simulation(get_rotor("caradonna-tung"), 8.0, preset("fast"), height_over_R=1.0)
        loads = [sim.step().thrust_n for _ in range(48)]
        assert sim.n_particles > 200  # more targets than the first block of the sum
        runs[threads] = (loads, sim.state, sim._particle_balance.fraction)
    (l1, s1, f1), (l2, s2, f2) = runs[1], runs[2]
    assert l1 == l2
    for name in s1.names():
        a, b = getattr(s1, name), getattr(s2, name)
        assert np.array_equal(a, b), name
    assert f1 == 0.5 and f2 != 0.5  # learned only where a worker ran


def test_a_step_that_fails_on_two_threads_leaves_no_worker_running(monkeypatch):
    from rotor_gym.kernels import _jit

    monkeypatch.setattr(_jit, "_threads", 2)
    sim = _with_a_nan_strength(30)
    assert sim.n_particles > 100  # more targets than the sum's first block: a worker is used
    before = sim._particle_balance.fraction
    with pytest.raises(SolverDivergenceError):
        sim.step()
    assert _jit._in_flight == 0
    assert sim._particle_balance.fraction != before  # the worker ran in the failed step, and was waited for
