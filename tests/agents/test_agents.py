"""agents/: hyperparameters, a PPO smoke run with callbacks and VecNormalize save/load,
resume, evaluation with the saved statistics, and the shared evaluation metrics."""

import inspect
import json
import math

import gymnasium as gym
import numpy as np
import pytest

import rotor_gym  # noqa: F401
from agents import baselines, evaluate, train_ppo
from agents.common import ENV_ID, STEP_ENV_ID, load_hyperparams
from rotor_gym.envs.controllers import FixedCollective, SinkRatePD
from rotor_gym.evaluation import format_table, run_episode, summarize


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_hyperparams_are_rl_zoo_format_and_valid_arguments(algo):
    import stable_baselines3
    import yaml

    with open(f"agents/hyperparams/{algo}.yml") as fh:
        raw = yaml.safe_load(fh)
    assert list(raw) == [ENV_ID]  # keyed by the env id, as rl-zoo3 expects
    hp = load_hyperparams(algo=algo)
    zoo_keys = {"env_kwargs", "n_envs", "n_timesteps", "policy", "normalize"}
    algo_args = set(inspect.signature(getattr(stable_baselines3, algo.upper()).__init__).parameters)
    unknown = set(hp) - zoo_keys - algo_args
    assert not unknown, f"not {algo.upper()} arguments: {unknown}"
    assert hp["normalize"] == {"norm_obs": True, "norm_reward": True}
    assert isinstance(hp["policy_kwargs"], dict)
    assert hp["env_kwargs"] == {"fidelity": "default"}  # the registered preset, for both algorithms
    if algo == "sac":
        assert hp["buffer_size"] >= hp["n_timesteps"]  # nothing of the run is forgotten
        # one gradient step per transition: train_freq env steps of n_envs workers each
        assert hp["gradient_steps"] == hp["train_freq"] * hp["n_envs"]


def test_sac_trains_checkpoints_its_replay_buffer_resumes_from_it_and_evaluates(tmp_path):
    """SAC through the same script: the yml's learner with an early start so that a short
    run updates; checkpoints carry the replay buffer, a resumed run starts with the
    transitions it had, and agents.evaluate loads the model as SAC from its run.json."""
    import yaml
    from stable_baselines3 import SAC

    from agents import train

    table = yaml.safe_load(open("agents/hyperparams/sac.yml"))
    table[ENV_ID].update(learning_starts=64, batch_size=32)
    hp_file = tmp_path / "sac.yml"
    hp_file.write_text(yaml.safe_dump(table))
    out = tmp_path / "sac"
    common = ["--algo", "sac", "--hyperparams", str(hp_file), "--n-envs", "2", "--vec-env", "dummy", "--fidelity", "bemt",
              "--eval-episodes", "1", "--no-progress", "--allow-dirty"]
    assert train.main(common + ["--seed", "2", "--timesteps", "256", "--eval-freq", "128", "--checkpoint-freq", "128",
                                "--out", str(out)]) == 0
    run = json.loads((out / "run.json").read_text())
    assert run["algo"] == "sac" and run["timesteps"] == 256 and run["hyperparams"]["gradient_steps"] == 2
    ckpt = out / "checkpoints" / "sac_256_steps.zip"
    buffer = out / "checkpoints" / "sac_replay_buffer_256_steps.pkl"
    assert ckpt.is_file() and buffer.is_file() and (out / "checkpoints" / "sac_vecnormalize_256_steps.pkl").is_file()
    # it learned, one gradient step per transition after the first 64: (256 - 64) / 2 calls x 2 steps
    assert SAC.load(out / "model.zip")._n_updates == 256 - 64
    resumed = tmp_path / "resumed"
    assert train.main(common + ["--seed", "2", "--timesteps", "320", "--eval-freq", "100000", "--checkpoint-freq", "100000",
                                "--resume", str(ckpt), "--out", str(resumed)]) == 0
    model = SAC.load(resumed / "model.zip")
    assert model.num_timesteps == 320 and model._n_updates == SAC.load(ckpt)._n_updates + (320 - 256) and json.loads((resumed / "run.json").read_text())["resumed_from"] == str(ckpt)
    buffer.unlink()
    with pytest.raises(FileNotFoundError, match="replay buffer"):
        train.main(common + ["--timesteps", "320", "--resume", str(ckpt), "--out", str(tmp_path / "no_buffer")])
    assert evaluate.trained_algo(out / "model.zip") == "sac"
    report = tmp_path / "eval.json"
    assert evaluate.main(["--model", str(out / "model.zip"), "--name", "sac", "--episodes", "1", "--json", str(report)]) == 0
    assert json.loads(report.read_text())["results"]["sac"]["summary"]["success_rate"] in (0.0, 1.0)
    with pytest.raises(SystemExit):
        train.parse_args(["--algo", "sac", "--n-steps", "64", "--out", str(out)])


@pytest.fixture(scope="module")
def smoke_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("ppo")
    argv = ["--seed", "3", "--timesteps", "256", "--n-steps", "64", "--n-envs", "2", "--fidelity", "short-wake",
            "--eval-freq", "128", "--eval-episodes", "1", "--checkpoint-freq", "128", "--out", str(out), "--no-progress",
            "--allow-dirty"]
    assert train_ppo.main(argv) == 0
    return out


def test_training_refuses_a_dirty_tree_without_allow_dirty(tmp_path, monkeypatch):
    import rotor_gym.bench

    monkeypatch.setattr(rotor_gym.bench, "source_revision", lambda: {"git_commit": "abc", "git_dirty": True})
    with pytest.raises(SystemExit, match="uncommitted changes"):
        train_ppo.main(["--out", str(tmp_path / "x"), "--timesteps", "10"])
    assert not (tmp_path / "x").exists()


def test_run_json_records_the_code_the_run_started_from(tmp_path, monkeypatch):
    """A run whose --out lies in the checkout makes the tree dirty as it writes: run.json
    records the tree as it was when training started, not as the run left it."""
    import rotor_gym.bench

    calls = []

    def revision():
        calls.append(1)
        return {"git_commit": "abc", "git_dirty": len(calls) > 1}  # clean at the start only

    monkeypatch.setattr(rotor_gym.bench, "source_revision", revision)
    out = tmp_path / "run"
    assert train_ppo.main(["--out", str(out), "--timesteps", "64", "--n-steps", "32", "--fidelity", "bemt",
                           "--vec-env", "dummy", "--eval-freq", "64", "--eval-episodes", "1", "--no-progress"]) == 0
    run = json.loads((out / "run.json").read_text())
    assert (run["git_commit"], run["git_dirty"], run["allow_dirty"]) == ("abc", False, False)


def test_smoke_training_writes_model_statistics_checkpoints_and_logs(smoke_run):
    out = smoke_run
    for name in ("model.zip", "vecnormalize.pkl", "best_model.zip", "best_vecnormalize.pkl", "evaluations.npz", "run.json"):
        assert (out / name).is_file(), name
    ckpts = sorted((out / "checkpoints").glob("ppo_*_steps.zip"))
    assert ckpts and all((c.with_name(c.name.replace("ppo_", "ppo_vecnormalize_").replace(".zip", ".pkl"))).is_file() for c in ckpts)
    assert any((out / "tb").rglob("events.out.tfevents.*"))
    run = json.loads((out / "run.json").read_text())
    assert run["timesteps"] >= 256 and run["seed"] == 3 and run["env_kwargs"]["fidelity"] == "short-wake"
    evals = np.load(out / "evaluations.npz")
    assert evals["results"].shape[0] >= 1 and "successes" in evals.files


def test_vecnormalize_statistics_load_for_evaluation_without_updating(smoke_run):
    from rotor_gym.evaluation import SB3Policy

    env = gym.make(ENV_ID, fidelity="fast")
    policy = SB3Policy(smoke_run / "model.zip", smoke_run / "vecnormalize.pkl", env=env)
    vn = policy.vecnormalize
    assert vn.training is False and vn.norm_reward is False
    mean_before = vn.obs_rms.mean.copy()
    obs, _ = env.reset(seed=5)
    for _ in range(5):
        obs, *_ = env.step(policy(obs))
    np.testing.assert_array_equal(vn.obs_rms.mean, mean_before)


def test_resume_goes_on_from_a_checkpoint(smoke_run, tmp_path):
    ckpt = sorted((smoke_run / "checkpoints").glob("ppo_*_steps.zip"), key=lambda p: int(p.stem.split("_")[1]))[-1]
    argv = ["--seed", "3", "--timesteps", "512", "--n-steps", "64", "--n-envs", "1", "--vec-env", "dummy",
            "--eval-freq", "100000", "--checkpoint-freq", "100000", "--resume", str(ckpt), "--out", str(tmp_path), "--no-progress",
            "--allow-dirty"]  # the refusal of a dirty tree has its own test
    assert train_ppo.main(argv) == 0
    run = json.loads((tmp_path / "run.json").read_text())
    assert run["timesteps"] >= 512 and run["resumed_from"] == str(ckpt)


def test_evaluate_script_writes_json_table(smoke_run, tmp_path, capsys):
    out = tmp_path / "eval.json"
    assert evaluate.main(["--model", str(smoke_run / "model.zip"), "--episodes", "1", "--json", str(out)]) == 0
    record = json.loads(out.read_text())
    summary = record["results"]["ppo"]["summary"]
    for key in ("success_rate", "touchdown_speed_mean_m_s", "touchdown_speed_max_m_s", "return_mean",
                "time_to_land_mean_s", "collective_activity_mean_deg_s", "thrust_fluctuation_mean"):
        assert key in summary
    assert "| ppo |" in capsys.readouterr().out


def test_bad_arguments_are_refused():
    with pytest.raises(SystemExit):
        train_ppo.parse_args(["--out", "x", "--timesteps", "0"])
    with pytest.raises(SystemExit):
        baselines.main(["--policies", "pd,nonsense", "--episodes", "1"])
    env = gym.make(STEP_ENV_ID, fidelity="fast")
    with pytest.raises(ValueError, match="offset_deg"):
        FixedCollective(env, offset_deg=-20.0)


def test_episode_metrics_agree_with_the_episode():
    env = gym.make(STEP_ENV_ID, fidelity="fast")
    m = run_episode(env, SinkRatePD(env), seed=11)
    dt = env.unwrapped.sim_dt
    assert m["landed"] and m["is_success"] == (m["touchdown_speed_m_s"] <= env.unwrapped.config.safe_touchdown_m_s)
    assert m["time_to_land_s"] == pytest.approx(m["steps"] * dt)
    assert 0.0 <= m["thrust_fluctuation"] < 0.5 and m["collective_activity_deg_s"] > 0.0
    # a fixed collective moves the collective once, from hover to the fixed value
    f = run_episode(env, FixedCollective(env, offset_deg=-0.5), seed=11)
    assert f["collective_activity_deg_s"] * f["steps"] * dt == pytest.approx(0.5, rel=1e-6)  # float32 action
    s = summarize([m, f])
    assert s["episodes"] == 2 and 0.0 <= s["success_rate"] <= 1.0
    assert s["touchdown_speed_max_m_s"] == max(x["touchdown_speed_m_s"] for x in (m, f) if math.isfinite(x["touchdown_speed_m_s"]))
    table = format_table({"pd": s})
    assert table.splitlines()[0].startswith("| policy |") and "| pd |" in table


def test_report_merges_tables_of_the_same_seeds_only(tmp_path):
    from agents.report import merge

    summary = {"success_rate": 1.0}
    a = {"seeds": [1000, 1049], "fidelity": "fast", "results": {"pd": {"summary": summary}}}
    b = {"seeds": [1000, 1049], "fidelity": "fast", "results": {"ppo": {"summary": summary}}}
    c = {"seeds": [0, 49], "fidelity": "fast", "results": {"x": {"summary": summary}}}
    for name, rec in (("a", a), ("b", b), ("c", c)):
        (tmp_path / f"{name}.json").write_text(json.dumps(rec))
    merged = merge([tmp_path / "a.json", tmp_path / "b.json"])
    assert set(merged["results"]) == {"pd", "ppo"}
    with pytest.raises(ValueError, match="seeds"):
        merge([tmp_path / "a.json", tmp_path / "c.json"])
    with pytest.raises(ValueError, match="twice"):
        merge([tmp_path / "a.json", tmp_path / "a.json"])


@pytest.mark.parametrize("task", [{}, {"gust_max_m_s": 1.0, "mass_variation": 0.1}], ids=["calm", "gusts"])
@pytest.mark.parametrize("model", ["ppo_seed0_gusts", "retrained_default/ppo_seed0_gusts"], ids=["shipped", "retrained"])
def test_the_shipped_policy_still_lands_softly_in_this_environment(model, task):
    """The shipped model (seed 0 trained in calm air, then in gusts: ppo_seed0_gusts) against
    the current environment, calm and in the harder variant: a change to the physics or the
    observations that the policy was not trained for shows up here. It was trained on the
    `default` preset of its commits, `coarse-tip` now, and is flown on today's `default`
    (the tip vortex resolved, the inboard sheet merged early), which it has not seen. Seed 0
    trained again, both stages, on today's `default` (agents/results/retrained_default/) is
    flown the same way on its own preset."""
    from pathlib import Path

    from rotor_gym.evaluation import SB3Policy

    from agents.evaluate import evaluation_env

    shipped = Path(__file__).resolve().parents[2] / "agents" / "results" / model
    if model.startswith("retrained_default"):
        assert json.loads((shipped / "run.json").read_text())["env_kwargs"]["fidelity"] == "default"
    env_id, kwargs = evaluation_env(shipped / "model.zip", None, task)  # its preset and decision interval
    env = gym.make(env_id, **kwargs)
    policy = SB3Policy(shipped / "model.zip", shipped / "vecnormalize.pkl", env=env)  # the final model
    v_safe = env.unwrapped.config.safe_touchdown_m_s
    for seed in (1000, 1001):  # the first evaluation seeds
        m = run_episode(env, policy, seed=seed)
        assert m["is_success"] and m["touchdown_speed_m_s"] <= v_safe, m


def test_the_shipped_policy_lands_at_half_the_step():
    """The shipped model, trained at coarse-tip's 30 deg step, flown at half-step (15 deg, the
    preset that carries the ground effect at z/R 1.5) with its decisions' flight time kept:
    it still touches down softly."""
    from pathlib import Path

    from rotor_gym.evaluation import SB3Policy

    from agents.evaluate import evaluation_env, make_env

    shipped = Path(__file__).resolve().parents[2] / "agents" / "results" / "ppo_seed0_gusts"
    env_id, kwargs = evaluation_env(shipped / "model.zip", "half-step")
    env = make_env(env_id, kwargs)
    assert env.unwrapped.config.control_interval_steps == 16
    policy = SB3Policy(shipped / "model.zip", shipped / "vecnormalize.pkl", env=env)
    m = run_episode(env, policy, seed=1000)
    assert m["is_success"] and m["touchdown_speed_m_s"] <= env.unwrapped.config.safe_touchdown_m_s, m


def test_a_model_flown_at_another_step_keeps_its_decisions_flight_time(tmp_path):
    """The shipped model decides every 8 steps of 4 ms (32 ms): at half-step that is 16
    steps of 2 ms, at fine 12 of 8/3 ms; a --set interval is kept as given, the PD (no model)
    keeps its own, and a model whose decisions are no whole number of the new steps is refused."""
    from pathlib import Path

    from agents.evaluate import evaluation_env
    from rotor_gym.envs import step_s

    shipped = Path(__file__).resolve().parents[2] / "agents" / "results" / "ppo_seed0_gusts" / "model.zip"
    assert evaluation_env(shipped, None)[1] == {"fidelity": "default"}
    for fidelity, k in (("half-step", 16), ("fine", 12), ("fast", None), ("bemt", None)):
        kwargs = evaluation_env(shipped, fidelity)[1]
        assert kwargs.get("control_interval_steps") == k, fidelity
        steps = kwargs.get("control_interval_steps", gym.spec(ENV_ID).kwargs["control_interval_steps"])
        assert steps * step_s(fidelity) == pytest.approx(8 * step_s("default"), rel=1e-12)
    assert evaluation_env(shipped, "half-step", {"control_interval_steps": 8})[1]["control_interval_steps"] == 8
    assert "control_interval_steps" not in evaluation_env(None, "half-step")[1]
    model = tmp_path / "model.zip"
    (tmp_path / "run.json").write_text(json.dumps({"env_id": ENV_ID, "env_kwargs": {"fidelity": "fine"}}))
    with pytest.raises(ValueError, match="control_interval_steps"):
        evaluation_env(model, "default")  # 8 steps of 8/3 ms are 5.33 steps of 4 ms


def test_init_from_starts_a_new_run_from_a_model_and_its_statistics(smoke_run, tmp_path):
    """Training across fidelities: the smoke run's model continues on the twin, counting
    its steps from zero, with the observation statistics it was trained with."""
    out = tmp_path / "fine_tune"
    argv = ["--seed", "4", "--timesteps", "128", "--n-steps", "64", "--n-envs", "2", "--fidelity", "bemt",
            "--eval-freq", "128", "--eval-episodes", "1", "--checkpoint-freq", "1000", "--out", str(out),
            "--no-progress", "--allow-dirty", "--vec-env", "dummy", "--init-from", str(smoke_run / "model.zip")]
    assert train_ppo.main(argv) == 0
    run = json.loads((out / "run.json").read_text())
    assert run["initialised_from"].endswith("model.zip") and run["env_kwargs"]["fidelity"] == "bemt"
    assert 128 <= run["timesteps"] < 256
    with pytest.raises(SystemExit):
        train_ppo.parse_args(["--out", str(out), "--init-from", "a.zip", "--resume", "b.zip"])


def test_report_refuses_rows_from_different_tasks_but_not_different_decision_intervals(tmp_path):
    from agents.evaluate import parse_settings
    from agents.report import merge

    summary = {"success_rate": 1.0}
    base = {"seeds": [1000, 1099], "fidelity": "default", "results": {}}
    recs = {
        "ppo": {**base, "env_kwargs": {"fidelity": "default", "control_interval_steps": 8}, "results": {"ppo": {"summary": summary}}},
        "pd": {**base, "env_kwargs": {"fidelity": "default"}, "results": {"pd": {"summary": summary}}},
        "gust": {**base, "env_kwargs": {"fidelity": "default", "gust_max_m_s": 1.0}, "results": {"g": {"summary": summary}}},
    }
    for name, rec in recs.items():
        (tmp_path / f"{name}.json").write_text(json.dumps(rec))
    assert set(merge([tmp_path / "ppo.json", tmp_path / "pd.json"])["results"]) == {"ppo", "pd"}
    with pytest.raises(ValueError, match="gust_max_m_s"):
        merge([tmp_path / "ppo.json", tmp_path / "gust.json"])
    assert parse_settings(["gust_max_m_s=1", "mass_variation=0.1", "rotor=caradonna-tung"]) == {
        "gust_max_m_s": 1, "mass_variation": 0.1, "rotor": "caradonna-tung"}
    with pytest.raises(ValueError, match="FIELD=VALUE"):
        parse_settings(["gust"])


def test_reward_threshold_is_the_pd_baselines_return_on_the_evaluation_seeds():
    """The registered threshold follows its rule: PD's mean return on seeds 1000-1099, acting at
    every solver step on -v0 at its registered configuration (agents/results/baselines.json),
    to one decimal; -v1 scores a trajectory the same way (next test) and carries the same."""
    from pathlib import Path

    record = json.loads((Path(__file__).resolve().parents[2] / "agents" / "results" / "baselines.json").read_text())
    assert record["seeds"] == [1000, 1099] and record["env_id"] == STEP_ENV_ID
    assert record["env_kwargs"] == {"fidelity": gym.spec(STEP_ENV_ID).kwargs["fidelity"]}
    for env_id in (STEP_ENV_ID, ENV_ID):
        assert gym.spec(env_id).reward_threshold == round(record["results"]["pd"]["summary"]["return_mean"], 1)


def test_the_agents_fly_the_registered_eight_seconds_at_any_presets_step():
    """The registered limits count actions at 4 ms (2000 steps, 250 decisions of 8 steps);
    the agents' environments keep 8 s of flight at half-step's 2 ms (4000, 500) and fine's
    8/3 ms (3000, 375), and add nothing at a 4 ms preset."""
    from agents.common import time_limit
    from rotor_gym.envs import FLIGHT_TIME_S

    for fidelity in ("default", "fast", "bemt"):
        assert time_limit(STEP_ENV_ID, {"fidelity": fidelity}) == {} == time_limit(ENV_ID, {"fidelity": fidelity})
    assert time_limit(STEP_ENV_ID, {"fidelity": "half-step"}) == {"max_episode_steps": 4000}
    assert time_limit(ENV_ID, {"fidelity": "half-step"}) == {"max_episode_steps": 500}
    assert time_limit("rotor_gym:" + ENV_ID, {"fidelity": "fine"}) == {"max_episode_steps": 375}
    assert time_limit(ENV_ID, {"fidelity": "default", "control_interval_steps": 4}) == {"max_episode_steps": 500}
    env = evaluate.make_env(STEP_ENV_ID, {"fidelity": "half-step"})
    assert env.spec.max_episode_steps * env.unwrapped.sim_dt == pytest.approx(FLIGHT_TIME_S, rel=1e-12)
    env.close()


def test_the_agents_task_is_the_step_environment_with_each_action_held_for_eight_steps():
    """-v1 = -v0 with control_interval_steps 8 and the same 8 s of flight: the same actions
    give the same flight, the same last observation and the same summed return."""
    k = gym.spec(ENV_ID).kwargs["control_interval_steps"]
    assert k == 8 and gym.spec(ENV_ID).max_episode_steps * k == gym.spec(STEP_ENV_ID).max_episode_steps
    assert {**gym.spec(STEP_ENV_ID).kwargs, "control_interval_steps": k} == gym.spec(ENV_ID).kwargs
    step_env, task = gym.make(STEP_ENV_ID, fidelity="bemt"), gym.make(ENV_ID, fidelity="bemt")
    step_env.reset(seed=3)
    task.reset(seed=3)
    rng = np.random.default_rng(0)
    ret_steps = ret_task = 0.0
    for _ in range(20):
        a = rng.uniform(-1.0, 1.0, size=1).astype(np.float32)
        obs_task, r, *_ = task.step(a)
        ret_task += r
        for _ in range(k):
            obs_step, r, *_ = step_env.step(a)
            ret_steps += r
    np.testing.assert_array_equal(obs_task, obs_step)
    assert ret_task == pytest.approx(ret_steps, rel=1e-12)


def test_report_gives_mean_and_spread_across_training_seeds_and_plots_their_curves(tmp_path):
    from agents.report import across_seeds, curve_groups, main
    from rotor_gym.evaluation import COLUMNS

    def summary(success, speed):
        row = {key: 0.0 for key, _, _ in COLUMNS}
        row.update(success_rate=success, touchdown_speed_mean_m_s=speed, return_mean=10 * success)
        return {"summary": row}

    results = {"ppo_seed0": summary(1.0, 0.1), "ppo_seed1": summary(0.8, 0.2), "ppo_seed2": summary(0.9, 0.3),
               "ppo_seed0_best": summary(1.0, 0.1), "pd": summary(1.0, 0.15),
               "ppo_seed0_gusts": summary(0.5, 0.4), "ppo_seed1_gusts": summary(0.7, 0.2), "sac_seed3": summary(0, 0)}
    stats = across_seeds(results)
    assert set(stats) == {"ppo", "ppo_gusts"}  # one best model or one SAC seed is no spread; pd is no seed
    assert stats["ppo_gusts"]["seeds"] == [0, 1]  # a variant is a group of its own, not more seeds of ppo
    assert stats["ppo_gusts"]["success_rate"]["mean"] == pytest.approx(0.6)
    assert stats["ppo"]["seeds"] == [0, 1, 2]
    assert stats["ppo"]["success_rate"]["mean"] == pytest.approx(0.9)
    assert stats["ppo"]["success_rate"]["std"] == pytest.approx(0.1)  # sample std of 1.0, 0.8, 0.9
    assert stats["ppo"]["touchdown_speed_mean_m_s"]["std"] == pytest.approx(0.1)
    files = []
    for name in ("ppo_seed0", "ppo_seed1", "ppo_seed2", "sac_seed0"):
        d = tmp_path / name
        d.mkdir()
        seed = int(name[-1])
        np.savez(d / "evaluations.npz", timesteps=np.array([100, 200]), results=np.ones((2, 3)) * seed,
                 successes=np.ones((2, 3)) * (seed % 2))
        (d / "evaluation.json").write_text(json.dumps({"seeds": [1000, 1001], "fidelity": "bemt",
                                                       "results": {name: summary(1.0, 0.1)}}))
        files.append(str(d / "evaluation.json"))
    out = tmp_path / "report.json"
    assert main(files + ["--json", str(out), "--curves", str(tmp_path / "curves.png")]) == 0
    assert json.loads(out.read_text())["across_seeds"]["ppo"]["seeds"] == [0, 1, 2]
    assert (tmp_path / "curves.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    groups = curve_groups([tmp_path / name for name in ("ppo_seed0", "ppo_seed1", "ppo_seed2", "sac_seed0")])
    assert {g: len(c) for g, c in groups.items()} == {"ppo": 3, "sac": 1}  # SAC's curve is not in PPO's band


def test_max_wall_time_stops_training_on_its_training_time_and_set_trains_on_a_harder_task(tmp_path):
    """--max-wall-time ends a run on training time (evaluations not counted), whatever
    --timesteps says; --set changes the task trained on, and the evaluation does not
    inherit it (it evaluates the task it is asked for)."""
    out = tmp_path / "timed"
    argv = ["--seed", "1", "--timesteps", "1000000", "--n-steps", "64", "--n-envs", "2", "--fidelity", "bemt",
            "--eval-freq", "128", "--eval-episodes", "1", "--checkpoint-freq", "100000", "--out", str(out),
            "--no-progress", "--allow-dirty", "--vec-env", "dummy", "--max-wall-time", "3",
            "--set", "gust_max_m_s=0.5", "--set", "mass_variation=0.05"]
    assert train_ppo.main(argv) == 0
    run = json.loads((out / "run.json").read_text())
    assert run["stopped_by_wall_time"] and run["timesteps"] < 1_000_000
    assert run["training_time_s"] >= 3.0 and run["evaluation_time_s"] > 0
    assert math.isclose(run["training_time_s"] + run["evaluation_time_s"], run["wall_time_s"])
    log = np.array(run["training_time_at_steps"])
    assert len(log) >= 2 and np.all(np.diff(log[:, 0]) > 0) and np.all(np.diff(log[:, 1]) > 0)
    assert run["env_config"]["gust_max_m_s"] == 0.5 and run["env_config"]["mass_variation"] == 0.05
    env_id, kwargs = evaluate.trained_env(out / "model.zip")
    assert env_id == ENV_ID and kwargs == {"fidelity": "bemt"}
    for bad in (["--max-wall-time", "0"], ["--set", "gust_max_m_s"]):
        with pytest.raises(SystemExit):
            train_ppo.parse_args(["--out", str(out)] + bad)


def test_ladder_trains_three_arms_on_one_budget_and_reports_them(tmp_path):
    """agents.ladder: the fine-tuning starts from the bemt model, gets the budget less the
    pre-training's time, the vortex-only run the whole budget; four evaluations; the report
    merges seeds and plots."""
    from agents import ladder

    out = tmp_path / "ladder_seed7"
    argv = ["run", "--seed", "7", "--budget", "6", "--bemt-timesteps", "128", "--fidelity", "short-wake",
            "--episodes", "1", "--eval-freq", "128", "--eval-episodes", "1", "--n-steps", "64", "--allow-dirty",
            "--out", str(out)]
    assert ladder.main(argv) == 0
    rec = json.loads((out / "ladder.json").read_text())
    runs = rec["runs"]
    pre = runs["bemt"]["training_time_s"]
    assert runs["fine_tune"]["initialised_from"].endswith("bemt/model.zip")
    assert runs["fine_tune"]["stopped_by_wall_time"] and runs["vortex"]["stopped_by_wall_time"]
    assert runs["fine_tune"]["training_time_s"] >= 6 - pre and runs["vortex"]["training_time_s"] >= 6
    assert runs["bemt"]["env_kwargs"]["fidelity"] == "bemt" and runs["vortex"]["env_kwargs"]["fidelity"] == "short-wake"
    assert {k: v["fidelity"] for k, v in rec["evaluations"].items()} == {
        "bemt_zero_shot": "short-wake", "bemt_on_bemt": "bemt", "fine_tune": "short-wake", "vortex": "short-wake"}
    assert ladder.main(["report", str(out), "--json", str(tmp_path / "ladder.json"),
                        "--plot", str(tmp_path / "ladder.png")]) == 0
    merged = json.loads((tmp_path / "ladder.json").read_text())
    assert set(merged["results"]) == {f"{k}_seed7" for k in rec["evaluations"]}
    first = merged["sources"][str(out)]["first_full_success_s"]
    assert set(first) == {"vortex", "fine_tune"}
    assert first["fine_tune"] is None or first["fine_tune"] >= pre  # the fine-tuning's clock starts after bemt
    assert (tmp_path / "ladder.png").stat().st_size > 1000
    with pytest.raises(SystemExit):
        ladder.main(["run", "--budget", "0", "--out", str(out)])
