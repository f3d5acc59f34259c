"""Evaluate a trained PPO or SAC model on the environment it was trained on (RotorGroundEffect-v1).

    python -m agents.evaluate --model agents/results/ppo_seed0/model.zip --episodes 50

Loads the model and the VecNormalize statistics saved beside it (training=False,
norm_reward=False), runs --episodes seeded episodes (seeds --seed-start, --seed-start+1,
...; the default 1000.. are never used in training, which seeds its workers 0.. and
its evaluation env 10000..), prints a table and writes --json: success rate, touchdown
speed (mean, max), mean return, time to land, collective activity and the thrust
fluctuation over the last two rotor revolutions.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from agents.common import AGENT_INTERFACE, ALGORITHMS, ENV_ID, limit_threads, machine, make_id, provenance, time_limit
from rotor_gym.fidelity import ENV_FIDELITIES

EVAL_SEED_START = 1000


def add_common_arguments(p):
    p.add_argument("--episodes", type=int, default=50)
    p.add_argument("--seed-start", type=int, default=EVAL_SEED_START)
    p.add_argument("--fidelity", default=None, choices=ENV_FIDELITIES,
                   help="solver preset (rotor_gym.fidelity); default: the one in the model's run.json, else the "
                        "registered environment's")
    p.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                   help="a LandingConfig field for this evaluation, e.g. --set gust_max_m_s=1 --set mass_variation=0.1")
    p.add_argument("--json", type=Path, default=None, help="write the results here")
    p.add_argument("--threads", type=int, default=None, help="numba threads (default: all cores)")


def make_env(env_id: str, env_kwargs: dict):
    import gymnasium as gym

    return gym.make(make_id(env_id), **env_kwargs, **time_limit(env_id, env_kwargs))


def parse_settings(items) -> dict:
    """--set FIELD=VALUE pairs as a dict (values as Python literals, else strings)."""
    import ast

    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"--set expects FIELD=VALUE, got {item!r}")
        try:
            out[key.strip()] = ast.literal_eval(value.strip())
        except (ValueError, SyntaxError):
            out[key.strip()] = value.strip()
    return out


def training_record(model: Path | None) -> dict:
    """The run.json beside a model (agents.train writes it), {} without one."""
    import json

    run = model.with_name("run.json") if model is not None else None
    return json.loads(run.read_text()) if run is not None and run.exists() else {}


def trained_algo(model: Path | None) -> str:
    """The algorithm a model was trained with (its run.json's), PPO without a run.json."""
    return training_record(model).get("algo", "ppo")


def trained_env(model: Path | None) -> tuple[str, dict]:
    """The env id, preset and agent interface (decision interval, shaping, time limit) of the
    run.json beside a model; the agents' registered task without one. What the model met in
    training besides (gusts, mass variation: `train --set`) is not carried over: the
    evaluation's task is what --set asks for."""
    record = training_record(model)
    kwargs = record.get("env_kwargs") or {}
    return record.get("env_id", ENV_ID), {k: v for k, v in kwargs.items() if k == "fidelity" or k in AGENT_INTERFACE}


def evaluation_env(model: Path | None, fidelity: str | None, overrides: dict | None = None) -> tuple[str, dict]:
    """The env id and env_kwargs a model is evaluated with (trained_env); --fidelity
    overrides the preset, --set adds to the task. A model flown at a preset with another
    solver step keeps the flight time of its decisions: its decision interval in solver
    steps is scaled (8 steps of 4 ms become 16 of 2 ms at half-step), unless --set names
    control_interval_steps; an interval that would not be a whole number of steps is refused."""
    import gymnasium as gym

    from rotor_gym.envs import LandingConfig, step_s

    env_id, kwargs = trained_env(model)
    registered = gym.spec(env_id).kwargs
    trained = kwargs.get("fidelity", registered.get("fidelity", "default"))
    if fidelity is not None:
        kwargs["fidelity"] = fidelity
    kwargs.setdefault("fidelity", "default")
    kwargs.update(overrides or {})
    if model is not None and "control_interval_steps" not in (overrides or {}):
        interval = kwargs.get("control_interval_steps", registered.get("control_interval_steps", 1))
        rotor = kwargs.get("rotor", LandingConfig.rotor)
        steps = interval * step_s(trained, rotor) / step_s(kwargs["fidelity"], rotor)
        if abs(steps - round(steps)) > 1e-9 * steps:
            raise ValueError(f"fidelity={kwargs['fidelity']!r}: the model's decisions of {interval} steps at "
                             f"{trained!r} are {steps:.4g} of its steps, not a whole number; pass "
                             f"--set control_interval_steps=N")
        if round(steps) != interval:
            kwargs["control_interval_steps"] = int(round(steps))
    return env_id, kwargs


def report(name_to_result: dict, args, extra: dict | None, env_id: str, env_kwargs: dict) -> dict:
    from rotor_gym.evaluation import finite_or_none, format_table
    from rotor_gym.io.files import write_json

    print(format_table({k: v["summary"] for k, v in name_to_result.items()}))
    record = {"env_id": env_id, "fidelity": env_kwargs["fidelity"], "env_kwargs": env_kwargs,
              "seeds": [args.seed_start, args.seed_start + args.episodes - 1],
              "results": name_to_result, "machine": machine(), "command": " ".join(sys.argv),
              **provenance(env_kwargs), **(extra or {})}
    if args.json is not None:
        write_json(args.json, finite_or_none(record))
    return record


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--model", type=Path, required=True, help="a PPO or SAC .zip")
    p.add_argument("--algo", choices=ALGORITHMS, default=None, help="default: the one in the model's run.json, else ppo")
    p.add_argument("--vecnormalize", type=Path, default=None,
                   help="its VecNormalize statistics (default: vecnormalize.pkl or best_vecnormalize.pkl beside the model)")
    p.add_argument("--name", default="ppo")
    add_common_arguments(p)
    args = p.parse_args(argv)
    if args.episodes < 1:
        p.error(f"--episodes={args.episodes} must be >= 1")
    limit_threads(1, args.threads)
    vecnorm = args.vecnormalize
    if vecnorm is None:
        stem = "best_vecnormalize.pkl" if args.model.stem.startswith("best") else "vecnormalize.pkl"
        vecnorm = args.model.with_name(stem)
    from rotor_gym.evaluation import SB3Policy, evaluate

    env_id, env_kwargs = evaluation_env(args.model, args.fidelity, parse_settings(args.set))
    env = make_env(env_id, env_kwargs)
    policy = SB3Policy(args.model, vecnorm, env=env, algo=args.algo or trained_algo(args.model))
    result = evaluate(env, policy, range(args.seed_start, args.seed_start + args.episodes), progress=True)
    env.close()
    report({args.name: result}, args, {"model": str(args.model), "vecnormalize": str(vecnorm)}, env_id, env_kwargs)
    return 0


if __name__ == "__main__":
    sys.exit(main())
