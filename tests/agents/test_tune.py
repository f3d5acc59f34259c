"""agents.tune: the search space holds the shipped hyperparameters and gives valid SB3
arguments; the search's seeds stay apart from the evaluation seeds; and (with rl-zoo3
installed) a two-trial search through rl-zoo3 writes its study, summary and best.yml."""

import inspect
import json

import pytest
import stable_baselines3

from agents import tune
from agents.common import ENV_ID, load_hyperparams
from agents.evaluate import EVAL_SEED_START


class _Trial:
    """An optuna.Trial stand-in that answers each suggestion from `values` (or the choice
    or bound named by `pick`), recording what was offered."""

    def __init__(self, values=None, pick="first"):
        self.values, self.pick, self.offered = values or {}, pick, {}

    def suggest_categorical(self, name, choices):
        self.offered[name] = ("categorical", list(choices))
        return self.values.get(name, choices[0] if self.pick == "first" else choices[-1])

    def suggest_float(self, name, low, high, log=False):
        self.offered[name] = ("float", (low, high))
        return self.values.get(name, low if self.pick == "first" else high)


@pytest.mark.parametrize("algo", ["ppo", "sac"])
@pytest.mark.parametrize("pick", ["first", "last"])
def test_every_corner_of_the_space_is_a_valid_sb3_configuration(algo, pick):
    hp = load_hyperparams(algo=algo)
    sampled = tune.SAMPLERS[algo](_Trial(pick=pick), 1, int(hp["n_envs"]), {})
    args = set(inspect.signature(getattr(stable_baselines3, algo.upper()).__init__).parameters)
    assert set(sampled) <= args, set(sampled) - args
    if algo == "ppo":
        assert sampled["batch_size"] <= sampled["n_steps"] * int(hp["n_envs"])
        assert set(sampled["policy_kwargs"]) == {"log_std_init", "net_arch"}
    else:
        assert sampled["batch_size"] <= hp["buffer_size"]
    assert set(sampled["policy_kwargs"]) >= {"net_arch"}


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_the_shipped_hyperparameters_are_a_point_of_the_space(algo):
    """The search starts from the shipped configuration: each sampled parameter's shipped value
    is one of its choices or inside its range (PPO's ent_coef 0 at the range's floor, 1e-8),
    and the point gives back the shipped SB3 arguments."""
    hp = load_hyperparams(algo=algo)
    point = tune.shipped_point(algo)
    assert set(point) == set(tune.space(algo))
    sampled = tune.SAMPLERS[algo](_Trial(point), 1, int(hp["n_envs"]), {})
    for name, value in sampled.items():
        if name == "policy_kwargs":
            for key, v in value.items():
                assert v == hp["policy_kwargs"][key], (key, v)
        elif name == "ent_coef" and hp[name] == 0:
            assert value == tune.space(algo)[name][1][0] <= 1e-8
        else:
            assert value == hp[name], (name, value, hp[name])


def test_search_seeds_stay_apart_from_the_evaluation_seeds(tmp_path):
    assert tune.SEARCH_SEED > EVAL_SEED_START + 100
    for seed in (EVAL_SEED_START - 1, EVAL_SEED_START, EVAL_SEED_START + 99):
        with pytest.raises(SystemExit):
            tune.parse_args(["--seed", str(seed), "--out", str(tmp_path)])
    with pytest.raises(SystemExit):
        tune.parse_args(["--trials", "0", "--out", str(tmp_path)])
    args = tune.parse_args(["--fidelity", "bemt", "--out", str(tmp_path)])
    argv = tune.zoo_argv(args, tmp_path / "study.log")
    assert argv[argv.index("--env") + 1] == ENV_ID and argv[argv.index("--seed") + 1] == str(tune.SEARCH_SEED)
    assert "-optimize" in argv and argv[-2:] == ["--env-kwargs", "fidelity:'bemt'"]


def test_a_two_trial_search_through_rl_zoo3_writes_its_record(tmp_path):
    pytest.importorskip("rl_zoo3", reason="rl-zoo3 is the optional [zoo] extra (pip install -e \".[zoo]\")")
    pytest.importorskip("pandas", reason="rl-zoo3 writes its report with pandas (the [zoo] extra)")
    import yaml

    out = tmp_path / "search"
    assert tune.main(["--fidelity", "bemt", "--trials", "2", "--shipped-trials", "1", "--timesteps", "512", "--evaluations", "1",
                      "--eval-episodes", "1", "--startup-trials", "1", "--threads", "1", "--out", str(out),
                      "--allow-dirty"]) == 0
    record = json.loads((out / "search.json").read_text())
    assert len(record["trials"]) == 2 and record["counts"]["COMPLETE"] >= 1
    assert record["trials"][0]["shipped"] and record["trials"][0]["params"] == tune.shipped_point("ppo")
    assert record["seed"] == tune.SEARCH_SEED and record["fidelity"] == "bemt"
    assert set(record["space"]) == set(record["trials"][0]["params"])
    best = record["best"]
    assert best["value"] == max(t["value"] for t in record["trials"] if t["state"] == "COMPLETE")
    entry = yaml.safe_load((out / "best.yml").read_text())[ENV_ID]
    assert entry["learning_rate"] == best["params"]["learning_rate"]
    assert entry["env_kwargs"] == {"fidelity": "default"}  # trains on the registered preset
    assert "log_std_init" in entry["policy_kwargs"]
    assert (out / "search.png").stat().st_size > 0
    (out / "search.png").unlink()
    assert tune.main(["--replot", "--out", str(out)]) == 0 and (out / "search.png").exists()
