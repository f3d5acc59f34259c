"""RotorGroundEffect-v0 against the Gymnasium and SB3 conventions (rl-conventions.md),
on the cheap "fast" vortex preset and on the "bemt" twin."""

import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest

import rotor_gym  # noqa: F401  (registers the environment)
from rotor_gym.envs import ENV_ID, RotorGroundEffectEnv
from rotor_gym.envs.controllers import SinkRatePD
from rotor_gym.evaluation import run_episode

FAST = {"fidelity": "fast"}


@pytest.fixture(autouse=True, params=["fast", "bemt"])
def fidelity(request, monkeypatch):
    """Every test runs on the cheapest vortex preset and on the low-fidelity twin (issue:
    the same environment suite passes on both)."""
    monkeypatch.setitem(FAST, "fidelity", request.param)
    return request.param


def make(**kw):
    return gym.make(ENV_ID, **{**FAST, **kw})


def rollout(env, seed, actions):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        out.append((obs, r, term, trunc))
        if term or trunc:
            break
    return out


def test_gymnasium_env_checker_passes_without_warnings():
    from gymnasium.utils.env_checker import check_env

    env = RotorGroundEffectEnv(**FAST)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env, skip_render_check=True)


def test_sb3_env_checker_passes():
    pytest.importorskip("stable_baselines3", reason="SB3 is in the test and train extras")
    from stable_baselines3.common.env_checker import check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(RotorGroundEffectEnv(**FAST), warn=True)


def test_passive_checker_through_make_and_plain_types():
    env = make()
    assert env.spec.max_episode_steps == 2000
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        obs, info = env.reset(seed=1)
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    assert type(reward) is float and type(terminated) is bool and type(truncated) is bool
    assert obs.dtype == np.float32 and env.observation_space.contains(obs)
    assert all(np.isscalar(v) for v in info.values())


def test_seeded_rollouts_repeat_exactly_and_seeds_differ():
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, size=(50, 1)).astype(np.float32)
    a = rollout(make(), 7, actions)
    b = rollout(make(), 7, actions)
    assert len(a) == len(b) == 51
    assert np.array_equal(a[0], b[0])
    for x, y in zip(a[1:], b[1:]):
        assert np.array_equal(x[0], y[0]) and x[1:] == y[1:]
    c = rollout(make(), 8, actions[:1])
    assert not np.array_equal(a[0], c[0])


def test_pickle_round_trip_gives_identical_steps():
    env = RotorGroundEffectEnv(**FAST)
    env.reset(seed=3)
    for _ in range(5):
        env.step(np.array([0.1], dtype=np.float32))
    clone = pickle.loads(pickle.dumps(env))
    for _ in range(5):
        x = env.step(np.array([-0.2], dtype=np.float32))
        y = clone.step(np.array([-0.2], dtype=np.float32))
        assert np.array_equal(x[0], y[0]) and x[1:4] == y[1:4]


def test_solver_snapshot_restore_reproduces_a_trajectory():
    env = RotorGroundEffectEnv(**FAST)
    env.reset(seed=5)
    state = (env.sim.snapshot(), env.vz, env.h_over_R, env.collective, env.thrust, env.torque)
    first = [env.step(np.array([0.3], dtype=np.float32))[0] for _ in range(5)]
    snap, env.vz, env.h_over_R, env.collective, env.thrust, env.torque = state
    env.sim.restore(snap)
    again = [env.step(np.array([0.3], dtype=np.float32))[0] for _ in range(5)]
    assert all(np.array_equal(a, b) for a, b in zip(first, again))


@pytest.mark.parametrize("mode", ["sync", "async"])
def test_vector_envs_agree_on_first_transitions(mode):
    envs = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode=mode, **FAST)
    obs, _ = envs.reset(seed=[11, 12])
    nxt = envs.step(np.zeros((2, 1), dtype=np.float32))[0]
    envs.close()
    for i, seed in enumerate((11, 12)):
        single = make()
        o, _ = single.reset(seed=seed)
        o2 = single.step(np.zeros(1, dtype=np.float32))[0]
        assert np.array_equal(obs[i], o) and np.array_equal(nxt[i], o2)


def test_sb3_subproc_vec_env_agrees():
    pytest.importorskip("stable_baselines3", reason="SB3 is in the test and train extras")
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv

    venv = make_vec_env(f"rotor_gym:{ENV_ID}", n_envs=2, seed=21, vec_env_cls=SubprocVecEnv, env_kwargs=FAST,
                        vec_env_kwargs={"start_method": "forkserver"})
    obs = venv.reset()
    venv.close()
    single = make()
    o, _ = single.reset(seed=21)
    assert np.array_equal(obs[0], o)


@pytest.mark.parametrize("policy", ["random", "min", "max"])
def test_observations_stay_in_bounds(policy):
    env = make()
    env.reset(seed=2)
    rng = np.random.default_rng(1)
    for _ in range(120):
        a = {"random": rng.uniform(-1, 1, 1), "min": [-1.0], "max": [1.0]}[policy]
        obs, reward, term, trunc, info = env.step(np.asarray(a, dtype=np.float32))
        # the raw observation: the returned one is clipped to the space, so it cannot fail
        raw = env.unwrapped.raw_observation()
        space = env.observation_space
        assert np.all(raw >= space.low) and np.all(raw <= space.high), raw
        assert env.observation_space.contains(obs) and np.isfinite(reward)
        if term or trunc:
            assert "is_success" in info
            break


def test_render_rgb_array_shape_and_dtype():
    env = make(render_mode="rgb_array")
    env.reset(seed=0)
    env.step(np.zeros(1, dtype=np.float32))
    img = env.render()
    assert img.dtype == np.uint8 and img.ndim == 3 and img.shape[2] == 3 and img.shape[0] > 100
    env.close()
    env.close()  # idempotent


def test_forced_divergence_ends_the_episode_with_a_finite_observation(fidelity):
    env = RotorGroundEffectEnv(**FAST)
    env.reset(seed=0)
    env.step(np.zeros(1, dtype=np.float32))
    if fidelity == "bemt":
        env.sim.inflow.v = float("nan")  # a broken inflow state: the twin must refuse it
    else:
        env.sim.restore(env.sim.state.replace(p_alpha=env.sim.p_alpha * 1e7))  # an absurd wake: the solver must refuse it
    for _ in range(3):
        obs, reward, terminated, truncated, info = env.step(np.zeros(1, dtype=np.float32))
        if terminated:
            break
    assert terminated and info["failure"] == "solver_diverged" and info["is_success"] is False
    assert np.all(np.isfinite(obs)) and np.isfinite(reward)


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="fidelity"):
        RotorGroundEffectEnv(fidelity="ultra")
    with pytest.raises(ValueError, match="touchdown_height_over_R"):
        RotorGroundEffectEnv(touchdown_height_over_R=0.0, **FAST)


@pytest.mark.parametrize("field,value,match", [
    ("start_sink_rate_m_s", (1.0, 0.0), r"start_sink_rate_m_s\[1\].*\[1"),
    ("max_sink_m_s", -3.0, r"max_sink_m_s.*-3"),
    ("max_climb_m_s", 0.0, r"max_climb_m_s"),
    ("collective_range_deg", (1.0, 2.0, 3.0), r"collective_range_deg must be two finite numbers"),
    ("start_height_over_R", "ab", r"start_height_over_R must be two finite numbers"),
    ("gust_onset_s", (0.1, float("nan")), r"gust_onset_s must be two finite numbers"),
    ("ceiling_over_R", 0.3, r"ceiling_over_R"),
    ("crash_penalty", -1.0, r"crash_penalty"),
    ("sparse_reward", 1, r"sparse_reward must be True or False"),
])
def test_bad_config_fields_name_the_field_and_the_allowed_range(field, value, match):
    with pytest.raises(ValueError, match=match):
        RotorGroundEffectEnv(**FAST, **{field: value})


def test_an_unknown_keyword_is_a_value_error_listing_the_allowed_fields():
    with pytest.raises(ValueError, match=r"unknown argument\(s\) \['hover_height'\].*start_height_over_R"):
        gym.make(ENV_ID, hover_height=2.0, **FAST)


@pytest.mark.parametrize("action,match", [(None, r"shape \(1,\)"), ([0.1, 0.2], r"shape \(1,\)"),
                                          (np.zeros((1, 1)), r"shape \(1,\)"), ("up", r"shape \(1,\)"),
                                          ([np.nan], "finite"), (np.array([np.inf], np.float32), "finite")])
def test_a_malformed_action_is_refused(action, match):
    env = RotorGroundEffectEnv(**FAST)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=match):
        env.step(action)
    env.step(np.array([0.1], dtype=np.float32))  # the episode goes on after a refused action
    env.step(0.1)  # a plain number is one action


def test_render_fps_is_the_control_rate_and_the_trace_starts_at_zero():
    env = RotorGroundEffectEnv(**FAST, render_mode="rgb_array")
    assert env.metadata["render_fps"] == round(1.0 / env.sim_dt)
    assert env.metadata["render_fps"] == pytest.approx(1.0 / env.sim_dt, rel=0.01)
    env.reset(seed=0)
    for _ in range(3):
        env.step(np.zeros(1, dtype=np.float32))
    times = [t for t, _, _ in env._trace]
    np.testing.assert_allclose(times, np.arange(4) * env.sim_dt, atol=1e-12)
    env.close()


def test_a_presets_step_is_its_azimuth_step_in_flight_time():
    """Caradonna-Tung turns at 1250 rpm: 30 deg is 4 ms of flight, 15 deg (half-step) 2 ms,
    20 deg (fine) 8/3 ms; the render rate follows."""
    for fidelity, dt in (("default", 0.004), ("half-step", 0.002), ("fine", 0.008 / 3.0)):
        env = RotorGroundEffectEnv(fidelity=fidelity)
        assert env.sim_dt == pytest.approx(dt, rel=1e-12), fidelity
        assert env.metadata["render_fps"] == round(1.0 / dt), fidelity


def test_episode_steps_give_the_registered_flight_time_at_each_step():
    from rotor_gym.envs import FLIGHT_TIME_S, episode_steps

    assert gym.spec(ENV_ID).max_episode_steps == episode_steps("default") == round(FLIGHT_TIME_S / 0.004)
    assert episode_steps("half-step") == 4000 and episode_steps("half-step", 8) == 500
    assert episode_steps("default", flight_time_s=2.0) == 500
    for bad, match in ((dict(fidelity="ultra"), "fidelity"), (dict(control_interval_steps=0), "control_interval_steps"),
                       (dict(flight_time_s=-1.0), "flight_time_s")):
        with pytest.raises(ValueError, match=match):
            episode_steps(**bad)


def test_rgb_array_render_leaves_the_pyplot_backend_alone():
    import matplotlib

    before = matplotlib.get_backend()
    env = RotorGroundEffectEnv(**FAST, render_mode="rgb_array")
    env.reset(seed=0)
    env.step(np.zeros(1, dtype=np.float32))
    assert env.render().shape[2] == 3
    env.close()
    assert matplotlib.get_backend() == before
    assert "matplotlib.pyplot" not in __import__("sys").modules or matplotlib.get_backend() == before


def test_thrust_rises_descending_into_ground_effect_at_fixed_collective():
    """A collective 0.6 deg below hover: the rotor sinks, and the ground lifts it."""
    env = RotorGroundEffectEnv(start_height_over_R=(2.0, 2.0), start_sink_rate_m_s=(0.3, 0.3), **FAST)
    obs, _ = env.reset(seed=0)
    hold = np.array([-0.1], dtype=np.float32)
    record = []
    for _ in range(1500):
        obs, r, term, trunc, info = env.step(hold)
        record.append((obs[0], obs[2]))
        if term:
            break
    h = np.array([x[0] for x in record])
    tw = np.array([x[1] for x in record])
    assert h.min() < 0.8
    far = tw[(h > 1.5) & (h < 1.9)].mean()
    near = tw[(h < 0.9)].mean()
    assert near > far + 0.03


def test_pd_baseline_lands_softly_on_five_seeds():
    env = make()
    pd = SinkRatePD(env)
    for seed in range(5):
        res = run_episode(env, pd, seed)
        assert res["is_success"], res


def test_hover_thrust_far_from_the_ground_matches_rotor_gym_hover(capsys, fidelity):
    """At the hover collective, 3.9 R up, the env's mean thrust over six revolutions lies among
    the two-revolution means of `rotor-gym hover --fidelity fast` (a free hover with the same
    solver settings, as long as the env's developed wake): within the range of those over the
    hover's last ten revolutions, widened by 1 % for the ground 3.9 R below (Cheeseman-Bennett:
    +0.4 %). The preset's revolution means scatter by 8-11 % (max - min over their mean,
    docs/fidelity.md), so a fixed tolerance would either miss a real offset or fail on noise."""
    if fidelity == "bemt":
        pytest.skip("a check of the vortex presets against rotor-gym hover; the twin's own hover is "
                    "checked against blade-element momentum theory in tests/theory/test_twin.py")
    import json

    from rotor_gym.cli import main as cli_main
    from rotor_gym.fidelity import FIDELITIES, developed_revolutions

    env = RotorGroundEffectEnv(start_height_over_R=(3.9, 3.9), start_sink_rate_m_s=(0.0, 0.0),
                               mass_variation=0.0, ceiling_over_R=6.0, **FAST)
    env.reset(seed=0)
    n = env.sim.steps_per_revolution
    thrust = np.mean([env.step(np.zeros(1, dtype=np.float32))[4]["thrust_n"] for _ in range(6 * n)])
    revolutions, average = developed_revolutions(FIDELITIES["fast"])
    assert cli_main(["hover", "--rotor", "caradonna-tung", "--collective", "8", "--revolutions", f"{revolutions:g}",
                      "--fidelity", "fast", "--json", "--no-progress"]) == 0
    reference = json.loads(capsys.readouterr().out)
    assert reference["dpsi_deg"] == pytest.approx(30.0)
    ct = np.asarray(reference["CT_history"])
    windows = reference["thrust_n"] / reference["CT"] * ct[-int(average) * n:].reshape(-1, 2 * n).mean(axis=1)
    assert 0.99 * windows.min() <= thrust <= 1.01 * windows.max(), (thrust, windows)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_vertical_gust_changes_thrust_with_its_sign_and_only_while_it_blows(seed):
    """An updraft through the disk lowers the inflow, so the blades' angle of attack and
    the thrust rise; a downdraft lowers them. Before the gust both runs are identical."""
    kw = dict(start_height_over_R=(2.5, 2.5), start_sink_rate_m_s=(0.0, 0.0), mass_variation=0.0, **FAST)
    calm = RotorGroundEffectEnv(**kw)
    gusty = RotorGroundEffectEnv(gust_max_m_s=1.0, gust_onset_s=(0.1, 0.2), gust_length_s=(0.4, 0.4), **kw)
    calm.reset(seed=seed)
    gusty.reset(seed=seed)
    amp, onset, length = gusty.gust
    assert amp != 0.0
    hold = np.zeros(1, dtype=np.float32)
    before, peak = [], []
    for _ in range(int((onset + 0.5 * length) / gusty.sim_dt)):
        _, _, _, _, ci = calm.step(hold)
        _, _, _, _, gi = gusty.step(hold)
        if gusty.t < onset:
            before.append(ci["thrust_n"] == gi["thrust_n"])
        else:
            peak.append(gi["thrust_n"] - ci["thrust_n"])
    assert before and all(before)
    assert np.sign(np.mean(peak[-10:])) == np.sign(amp)
    with pytest.raises(ValueError, match="gust_max_m_s"):
        RotorGroundEffectEnv(gust_max_m_s=-1.0, **FAST)


def test_an_episode_the_time_limit_truncates_is_not_a_success():
    env = make(max_episode_steps=30)  # far from the ground after 30 steps
    env.reset(seed=0)
    hover = np.zeros(1, dtype=np.float32)
    for _ in range(30):
        obs, reward, term, trunc, info = env.step(hover)
    assert trunc and not term and info["is_success"] is False


def test_registration_carries_time_limit_and_reward_threshold():
    spec = gym.spec(ENV_ID)
    assert spec.max_episode_steps == 2000 and spec.reward_threshold is not None
    assert spec.entry_point == "rotor_gym.envs.landing:RotorGroundEffectEnv"
    assert gym.make("rotor_gym:" + ENV_ID, fidelity="fast").spec.id == ENV_ID


def test_touchdown_reward_is_softer_is_better_and_a_crash_is_worse_than_any_success():
    env = RotorGroundEffectEnv(**FAST)
    c = env.config
    v_safe = c.safe_touchdown_m_s
    speeds = np.linspace(0.0, v_safe, 11)
    safe = np.array([env.touchdown_reward(v) for v in speeds])
    assert np.all(np.diff(safe) < 0)  # strictly softer is better inside the safe band
    # the documented end points: the whole bonus at rest, (1 - grading) of it at v_safe
    assert safe[0] == pytest.approx(c.touchdown_bonus)
    assert safe[-1] == pytest.approx(c.touchdown_bonus * (1.0 - c.touchdown_grading))
    crashes = np.array([env.touchdown_reward(v) for v in np.linspace(1.001 * v_safe, 10 * v_safe, 50)])
    assert np.all(crashes < safe.min()) and np.all(np.diff(crashes) <= 0)
    assert crashes.min() == pytest.approx(-c.crash_penalty)  # capped
    # the grading is a validated field
    with pytest.raises(ValueError, match="touchdown_grading"):
        RotorGroundEffectEnv(touchdown_grading=1.5, **FAST)


def test_shaping_potential_charges_speed_only_near_the_ground():
    env = RotorGroundEffectEnv(**FAST)
    c = env.config
    td, v_safe = c.touchdown_height_over_R, c.safe_touchdown_m_s
    far = td + c.shaping_speed_height_over_R
    # at or above the ramp's top the vertical speed costs nothing: only the height counts
    for vz in (-2.0, 0.0, 1.0):
        assert env._potential(far + 0.5, vz) == pytest.approx(-c.shaping_height * (far + 0.5 - td))
    # at touchdown only the speed counts, with its full weight; halfway, half of it
    assert env._potential(td, -v_safe) == pytest.approx(-c.shaping_speed)
    half = td + 0.5 * c.shaping_speed_height_over_R
    assert env._potential(half, -v_safe) == pytest.approx(-c.shaping_height * (half - td) - 0.5 * c.shaping_speed)


def test_shaping_rewards_telescope_over_an_episode():
    env = RotorGroundEffectEnv(**FAST)
    obs, _ = env.reset(seed=3)
    phi0 = env._potential(env.h_over_R, env.vz)
    total = 0.0
    for k in range(40):
        _, _, term, _, info = env.step(np.array([np.sin(0.3 * k)], dtype=np.float32))
        total += info["reward_shaping"]
        assert not term
    assert total == pytest.approx(env._potential(env.h_over_R, env.vz) - phi0, abs=1e-9)


def test_a_decision_interval_is_k_solver_steps_with_their_rewards_summed():
    k = 4
    held = RotorGroundEffectEnv(**FAST, control_interval_steps=k)
    plain = RotorGroundEffectEnv(**FAST)
    held.reset(seed=5)
    plain.reset(seed=5)
    for n in range(6):
        a = np.array([0.3 * np.sin(n)], dtype=np.float32)
        obs, reward, term, trunc, info = held.step(a)
        rewards = [plain.step(a)[1] for _ in range(k)]
        assert held.sim.step_index == plain.sim.step_index
        assert reward == pytest.approx(sum(rewards), rel=1e-12, abs=1e-12)
        assert np.array_equal(obs, plain._observation())
        assert sum(info[f"reward_{t}"] for t in ("shaping", "effort", "smoothness", "step_cost", "terminal")) == \
            pytest.approx(reward, rel=1e-12, abs=1e-12)


def test_gamma_consistent_shaping_sums_to_minus_the_start_potential():
    """With Phi = 0 at the terminal state, sum_t gamma^t F_t = -Phi(s_0) over any episode
    that terminates: the shaping cannot change which policy is optimal."""
    gamma = 0.99
    env = RotorGroundEffectEnv(**FAST, shaping_gamma=gamma, start_height_over_R=(0.64, 0.65),
                               start_sink_rate_m_s=(0.5, 0.6))
    env.reset(seed=1)
    phi0 = env._potential(env.h_over_R, env.vz)
    total, discount = 0.0, 1.0
    for _ in range(400):
        _, _, term, trunc, info = env.step(np.array([-1.0], dtype=np.float32))
        total += discount * info["reward_shaping"]
        discount *= gamma
        if term or trunc:
            break
    assert term and not trunc
    assert total == pytest.approx(-phi0, rel=1e-12, abs=1e-9)
    with pytest.raises(ValueError, match="shaping_gamma"):
        RotorGroundEffectEnv(**FAST, shaping_gamma=1.5)


def test_max_flight_time_truncates_and_is_not_a_success():
    env = RotorGroundEffectEnv(**FAST, max_flight_time_s=0.05, control_interval_steps=3)
    env.reset(seed=0)
    steps = 0
    while True:
        _, _, term, trunc, info = env.step(np.zeros(1, dtype=np.float32))
        steps += 1
        if term or trunc:
            break
    assert trunc and not term and info["is_success"] is False and info["failure"] == "time_limit"
    assert env.t == pytest.approx(np.ceil(0.05 / env.sim_dt - 1e-9) * env.sim_dt)
    assert steps == int(np.ceil(np.ceil(0.05 / env.sim_dt - 1e-9) / 3))
