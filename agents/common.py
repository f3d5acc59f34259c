"""What the agent scripts share: the hyperparameter file, thread limits, output paths."""

from __future__ import annotations

import ast
import os
from pathlib import Path

from rotor_gym.envs import ENV_ID as STEP_ENV_ID  # noqa: F401 (re-exported; one solver step an action, the PD's env)
from rotor_gym.envs import ENV_ID_V1 as ENV_ID  # the landing task the agents learn: 8 solver steps a decision
from rotor_gym.parallel import worker_environment  # noqa: F401 (re-exported)


def make_id(env_id: str = ENV_ID) -> str:
    """The module-qualified id: gym.make imports rotor_gym itself, also in fresh worker processes."""
    return "rotor_gym:" + env_id


MAKE_ID = make_id(ENV_ID)


def time_limit(env_id: str, env_kwargs: dict) -> dict:
    """gym.make's `max_episode_steps` for the registered flight time (8 s) at env_kwargs'
    preset and decision interval, where it differs from the registered limit, which counts
    actions at the 4 ms step and the registered decision interval ({} where it does not,
    as at every 4 ms preset with the registered interval)."""
    import gymnasium as gym

    from rotor_gym.envs import LandingConfig, episode_steps

    spec = gym.spec(env_id.split(":")[-1])
    kwargs = {**spec.kwargs, **env_kwargs}
    steps = episode_steps(kwargs.get("fidelity", "default"), kwargs.get("control_interval_steps", 1),
                          kwargs.get("rotor", LandingConfig.rotor))
    return {} if steps == spec.max_episode_steps else {"max_episode_steps": steps}

# how a policy meets the task (its decision interval, shaping and time limit): a model is
# evaluated with the interface it was trained with, the task itself (fidelity aside:
# gusts, mass variation) is what the evaluation asks for
AGENT_INTERFACE = ("control_interval_steps", "shaping_gamma", "max_flight_time_s")
ALGORITHMS = ("ppo", "sac")  # Stable-Baselines3 classes by their rl-zoo3 names


def hyperparams_file(algo: str = "ppo") -> Path:
    """agents/hyperparams/<algo>.yml, the file rl-zoo3 reads for that algorithm."""
    if algo not in ALGORITHMS:
        raise ValueError(f"algo={algo!r} is not one of {ALGORITHMS}")
    return Path(__file__).resolve().parent / "hyperparams" / f"{algo}.yml"



def load_hyperparams(path=None, env_id: str = ENV_ID, algo: str = "ppo") -> dict:
    """The rl-zoo3 entry for `env_id` in `path` (default: the algorithm's file), with its
    string fields turned into Python values."""
    import yaml

    path = hyperparams_file(algo) if path is None else path
    with open(path) as fh:
        table = yaml.safe_load(fh)
    if env_id not in table:
        raise ValueError(f"{path} has no entry for env id {env_id!r} (has {sorted(table)})")
    hp = dict(table[env_id])
    for key in ("normalize", "policy_kwargs"):
        if isinstance(hp.get(key), str):
            hp[key] = _literal(hp[key])
    hp["n_timesteps"] = int(hp["n_timesteps"])
    return hp


def _literal(text: str):
    """Parse "{'a': 1}" or "dict(a=1, b=dict(c=[2]))" without eval."""
    tree = ast.parse(text, mode="eval").body

    def conv(node):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "dict" and not node.args:
            return {kw.arg: conv(kw.value) for kw in node.keywords}
        return ast.literal_eval(node)

    return conv(tree)


def limit_threads(n_workers: int, threads_per_worker: int | None = None) -> int:
    """Numba threads per environment worker so that workers x threads <= cores.

    Limits this process's solver-kernel threads (rotor_gym.kernels.set_threads), numba
    threads (numba.set_num_threads, a runtime mask) and torch threads, and returns the
    count; `worker_environment` passes it to worker processes.
    This process's NUMBA_NUM_THREADS is left alone: numba re-reads it whenever it compiles
    and refuses a value that differs from the thread pool it already launched.
    """
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    if threads_per_worker is None:
        threads_per_worker = max(1, cores // max(1, n_workers))
    if threads_per_worker < 1:
        raise ValueError(f"threads_per_worker={threads_per_worker} must be >= 1")
    import numba
    import torch

    from rotor_gym.kernels import set_threads

    numba.set_num_threads(min(threads_per_worker, numba.config.NUMBA_NUM_THREADS))
    set_threads(threads_per_worker)  # the solver's kernels spread work over their own threads
    torch.set_num_threads(1)  # a 64x64 MLP: more threads only add synchronisation
    return threads_per_worker


def provenance(env_kwargs: dict | None = None) -> dict:
    """What a result was made with: the package version, the git commit (None outside a
    checkout; `git_dirty` when the tree had changes) and the environment's whole
    LandingConfig, reward weights included, so that a table row can be traced to the code."""
    import dataclasses

    import rotor_gym
    from rotor_gym.bench import source_revision
    from rotor_gym.envs.landing import LandingConfig

    config = {k: v for k, v in (env_kwargs or {}).items() if k not in ("fidelity", "render_mode")}
    return {"rotor_gym_version": rotor_gym.__version__, **source_revision(),
            "env_config": dataclasses.asdict(LandingConfig(**config))}


def machine() -> dict:
    from rotor_gym.bench import machine as _machine

    return _machine()


def train_run(argv: list[str]) -> dict:
    """agents.train in this process with these arguments; its run.json record."""
    from agents import train

    return train.train(train.parse_args(argv))


def evaluate_run(name: str, model: Path, fidelity: str, episodes: int, path: Path) -> dict:
    """agents.evaluate of `model` as row `name` on `episodes` evaluation seeds of `fidelity`, in
    a process of its own with one numba thread (several can run side by side); writes `path`
    (and the run's output beside it, .log) and returns its record."""
    import json
    import subprocess
    import sys

    from agents.evaluate import EVAL_SEED_START

    cmd = [sys.executable, "-m", "agents.evaluate", "--model", str(model), "--name", name, "--fidelity", fidelity,
           "--episodes", str(episodes), "--seed-start", str(EVAL_SEED_START), "--threads", "1", "--json", str(path)]
    root = str(Path(__file__).resolve().parents[1])  # where `agents` is importable from, whatever the cwd
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in (root, os.environ.get("PYTHONPATH")) if p)}
    with open(Path(path).with_suffix(".log"), "w") as log:
        subprocess.run(cmd, check=True, stdout=log, stderr=subprocess.STDOUT, env=env)
    return json.loads(Path(path).read_text())
