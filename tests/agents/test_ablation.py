"""agents/ablation.py: the one-step-a-decision learner is ppo.yml's on the finer clock, and a
small ablation trains, evaluates, resumes and reports on both env ids."""

import json
import math

import numpy as np
import pytest
import yaml

from agents import ablation
from agents.common import ENV_ID, STEP_ENV_ID, load_hyperparams
from rotor_gym.envs import DECISION_INTERVAL_V1


def test_the_one_step_learner_is_the_shipped_one_at_the_same_horizons_and_flight_time():
    with open(ablation.V0_HYPERPARAMS) as fh:
        assert list(yaml.safe_load(fh)) == [STEP_ENV_ID]
    k1, k8 = load_hyperparams(ablation.V0_HYPERPARAMS, env_id=STEP_ENV_ID), load_hyperparams(env_id=ENV_ID)
    k = DECISION_INTERVAL_V1
    # the same discount and advantage horizons in seconds of flight
    assert k1["gamma"] ** k == pytest.approx(k8["gamma"], rel=1e-12)
    assert k1["gae_lambda"] ** k == pytest.approx(k8["gae_lambda"], rel=1e-12)
    # the same flight per update and in all, in as many minibatches
    for key in ("n_steps", "batch_size", "n_timesteps"):
        assert k1[key] == k * k8[key], key
    rest = set(k8) - {"gamma", "gae_lambda", "n_steps", "batch_size", "n_timesteps"}
    assert set(k1) - {"gamma", "gae_lambda", "n_steps", "batch_size", "n_timesteps"} == rest
    assert {q: k1[q] for q in rest} == {q: k8[q] for q in rest}
    assert ablation.step_gamma() ** k == pytest.approx(k8["gamma"], rel=1e-12)


def test_ablation_trains_each_arm_on_its_env_id_evaluates_resumes_and_reports(tmp_path, monkeypatch):
    from agents.report import curve_groups
    from agents.report import main as report

    out = tmp_path / "ablation"
    argv = ["--seeds", "5", "--arms", "k1_invariant", "k8", "--timesteps", "128", "--n-steps", "32",
            "--eval-freq", "64", "--eval-episodes", "1", "--episodes", "2", "--allow-dirty", "--out", str(out)]
    files = ablation.run(ablation.parse_args(argv))
    assert [f.parent.name for f in files] == ["k1_invariant_seed5", "k8_seed5"]
    k1 = json.loads((out / "k1_invariant_seed5" / "run.json").read_text())
    k8 = json.loads((out / "k8_seed5" / "run.json").read_text())
    assert (k1["env_id"], k8["env_id"]) == (STEP_ENV_ID, ENV_ID)
    assert 8 * 128 <= k1["timesteps"] < 8 * 128 + 2 * 8 * 32 and 128 <= k8["timesteps"] < 128 + 2 * 32
    assert k1["env_kwargs"]["shaping_gamma"] == pytest.approx(ablation.step_gamma(), rel=1e-15)
    assert "shaping_gamma" not in k8["env_kwargs"] and k8["env_kwargs"]["fidelity"] == "bemt"
    for f in files:
        rec = json.loads(f.read_text())
        assert rec["env_id"] == json.loads((f.parent / "run.json").read_text())["env_id"]  # evaluated on its task
        assert rec["seeds"] == [1000, 1001] and list(rec["results"]) == [f.parent.name]
        assert math.isfinite(rec["results"][f.parent.name]["summary"]["return_mean"])

    # done arms are not run again: an interrupted ablation goes on where it stopped
    monkeypatch.setattr(ablation, "train_run", lambda argv: pytest.fail("trained again"))
    assert ablation.run(ablation.parse_args(argv)) == files

    # against flight time the k1 run's evaluations fall where the k8 run's do
    groups = curve_groups([out / "k1_invariant_seed5", out / "k8_seed5"], solver_steps=True)
    np.testing.assert_array_equal(groups["k1_invariant"][0][0], groups["k8"][0][0])
    assert report([str(f) for f in files] + ["--curves", str(tmp_path / "c.png"), "--solver-steps"]) == 0

    with pytest.raises(SystemExit):
        ablation.parse_args(["--out", str(out), "--timesteps", "0"])
