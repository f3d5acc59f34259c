"""Train PPO or SAC on RotorGroundEffect-v1 (the landing task: 8 solver steps a decision).

    python -m agents.train --algo ppo --seed 0 --out runs/ppo_seed0
    python -m agents.train --algo sac --seed 0 --out runs/sac_seed0

(`python -m agents.train_ppo` is `--algo ppo`.) Hyperparameters come from
agents/hyperparams/<algo>.yml (the files rl-zoo3 reads too), the entry of --env-id
(RotorGroundEffect-v0, one solver step a decision, has its own file: --hyperparams
agents/hyperparams/ppo_v0.yml, the ablation's);
--timesteps, --fidelity and --set (a LandingConfig field: gusts, mass variation) override it;
--max-wall-time stops the run after that many seconds of training, whatever its step count
(for comparisons at equal wall time; the time the evaluation callback spends is not counted,
so that a policy that hovers through its evaluations is not charged for them). The run
writes into --out:

    model.zip, vecnormalize.pkl      the final policy and its observation statistics
    best_model.zip, best_vecnormalize.pkl   the best policy seen by the evaluation callback
    checkpoints/                     every --checkpoint-freq steps, each with its statistics
                                     (and SAC's replay buffer)
    evaluations.npz                  EvalCallback's log (returns, lengths, successes)
    tb/                              TensorBoard logs
    run.json                         seed, hyperparameters, steps, wall time (in all, in
                                     evaluations, and the training time after every PPO
                                     rollout or as many SAC steps), machine

Resume with --resume OUT/checkpoints/<algo>_<N>_steps.zip: the statistics saved beside it
(and SAC's replay buffer) are loaded and training goes on to --timesteps in total.
"""

from __future__ import annotations

import argparse
import re
import sys
import time
from pathlib import Path

from agents.common import (ALGORITHMS, ENV_ID, STEP_ENV_ID, hyperparams_file, limit_threads, load_hyperparams, machine,
                           make_id, provenance, time_limit, worker_environment)
from rotor_gym.fidelity import ENV_FIDELITIES


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--algo", choices=ALGORITHMS, default="ppo")
    p.add_argument("--env-id", choices=(ENV_ID, STEP_ENV_ID), default=ENV_ID,
                   help=f"the task (default {ENV_ID}: 8 solver steps a decision; {STEP_ENV_ID}: one); the yml's entry "
                        "of that id is read")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--timesteps", type=int, default=None, help="total environment steps (default: the yml's n_timesteps)")
    p.add_argument("--fidelity", default=None, choices=ENV_FIDELITIES, help="default: the yml's env_kwargs")
    p.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                   help="a LandingConfig field to train with, e.g. --set gust_max_m_s=1 --set mass_variation=0.1")
    p.add_argument("--max-wall-time", type=float, default=None, metavar="SECONDS",
                   help="stop after this many seconds of training (the model and statistics are saved as at the end)")
    p.add_argument("--out", type=Path, required=True, help="output directory")
    p.add_argument("--n-envs", type=int, default=None, help="SubprocVecEnv workers (default: the yml's n_envs)")
    p.add_argument("--threads-per-env", type=int, default=None, help="numba threads per worker (default: cores // n_envs)")
    p.add_argument("--eval-freq", type=int, default=5_000, help="evaluate every this many steps (all workers together)")
    p.add_argument("--eval-episodes", type=int, default=5)
    p.add_argument("--checkpoint-freq", type=int, default=10_000, help="save every this many steps (all workers together)")
    p.add_argument("--resume", type=Path, default=None, help="a checkpoint .zip to go on from")
    p.add_argument("--init-from", type=Path, default=None,
                   help="a model .zip (with its vecnormalize.pkl or best_vecnormalize.pkl beside it) to start from, "
                        "e.g. one trained at another fidelity; training then counts its steps from 0")
    p.add_argument("--hyperparams", type=Path, default=None, help="default: agents/hyperparams/<algo>.yml")
    p.add_argument("--n-steps", type=int, default=None, help="PPO: override the yml's n_steps (rollout length per worker)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--allow-dirty", action="store_true",
                   help="train from a source tree with uncommitted changes (recorded in run.json as git_dirty)")
    p.add_argument("--vec-env", choices=("subproc", "dummy"), default="subproc",
                   help="dummy runs the workers in this process (for tests and debugging)")
    args = p.parse_args(argv)
    if args.resume is not None and args.init_from is not None:
        p.error("--resume and --init-from exclude each other")
    for name in ("timesteps", "n_envs", "n_steps", "eval_freq", "eval_episodes", "checkpoint_freq"):
        v = getattr(args, name)
        if v is not None and v < 1:
            p.error(f"--{name.replace('_', '-')}={v} must be >= 1")
    if args.n_steps is not None and args.algo != "ppo":
        p.error(f"--n-steps is PPO's rollout length; --algo {args.algo} has none")
    if args.hyperparams is None:
        args.hyperparams = hyperparams_file(args.algo)
    if args.max_wall_time is not None and not args.max_wall_time > 0:
        p.error(f"--max-wall-time={args.max_wall_time} must be > 0 seconds")
    from agents.evaluate import parse_settings

    try:
        args.settings = parse_settings(args.set)
    except ValueError as exc:
        p.error(str(exc))
    return args


def _beside(checkpoint: Path, what: str) -> Path:
    """CheckpointCallback names its files <algo>_<N>_steps.zip, <algo>_vecnormalize_<N>_steps.pkl
    and <algo>_replay_buffer_<N>_steps.pkl; a final or best model has vecnormalize.pkl or
    best_vecnormalize.pkl beside it."""
    m = re.fullmatch(r"(.*)_(\d+)_steps", checkpoint.stem)
    if m:
        return checkpoint.with_name(f"{m.group(1)}_{what}_{m.group(2)}_steps.pkl")
    return checkpoint.with_name(checkpoint.stem.replace("model", what) + ".pkl")


def _vecnormalize_beside(checkpoint: Path) -> Path:
    candidate = _beside(checkpoint, "vecnormalize")
    if not candidate.exists():
        raise FileNotFoundError(f"no VecNormalize statistics beside {checkpoint} (looked for {candidate})")
    return candidate


def train(args) -> dict:
    hp = load_hyperparams(args.hyperparams, env_id=args.env_id, algo=args.algo)
    make = make_id(args.env_id)
    env_kwargs = dict(hp.pop("env_kwargs", {}) or {})
    if args.fidelity is not None:
        env_kwargs["fidelity"] = args.fidelity
    env_kwargs.update(args.settings)
    # the code the run starts from: an --out inside the checkout makes the tree dirty as the
    # run writes its files, which says nothing of the code that trained
    source = provenance(env_kwargs)
    if source["git_dirty"] and not args.allow_dirty:
        raise SystemExit("train: the source tree has uncommitted changes, so the results could not be traced to a "
                         "commit; commit them, or pass --allow-dirty (recorded in run.json)")
    n_envs = args.n_envs or int(hp.pop("n_envs", 1))
    hp.pop("n_envs", None)
    timesteps = args.timesteps or hp["n_timesteps"]
    hp.pop("n_timesteps")
    normalize = hp.pop("normalize", {}) or {}
    policy = hp.pop("policy")
    if args.n_steps is not None:
        hp["n_steps"] = args.n_steps
        hp["batch_size"] = min(hp.get("batch_size", 64), args.n_steps * n_envs)
    threads = limit_threads(n_envs, args.threads_per_env)

    import rotor_gym  # noqa: F401  registers the env, warms the numba cache below
    import stable_baselines3
    from stable_baselines3.common.callbacks import BaseCallback, CallbackList, CheckpointCallback, EvalCallback
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize

    from rotor_gym.io.files import atomic_path, write_json

    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    # compile (or load) the kernels and the hover wake once here, before the workers start
    import gymnasium as gym

    # the registered flight time at any preset's step (env_kwargs, as recorded, leave it out)
    make_kwargs = {**env_kwargs, **time_limit(args.env_id, env_kwargs)}
    warm = gym.make(make, **make_kwargs)
    warm.reset(seed=args.seed)
    warm.close()

    vec_cls, vec_kwargs = (SubprocVecEnv, {"start_method": "forkserver"}) if args.vec_env == "subproc" else (DummyVecEnv, {})
    with worker_environment(threads):
        venv = make_vec_env(make, n_envs=n_envs, seed=args.seed, env_kwargs=make_kwargs, vec_env_cls=vec_cls,
                            vec_env_kwargs=vec_kwargs)
    eval_env = make_vec_env(make, n_envs=1, seed=args.seed + 10_000, env_kwargs=make_kwargs)  # Monitor-wrapped
    gamma = hp.get("gamma", 0.99)
    algorithm = getattr(stable_baselines3, args.algo.upper())
    start = args.resume or args.init_from
    if start is not None:
        # the observation statistics travel with the policy (they define its inputs)
        venv = VecNormalize.load(str(_vecnormalize_beside(start)), venv)
        venv.training = True
        model = algorithm.load(start, env=venv, device="cpu", tensorboard_log=str(out / "tb"))
        buffer = _beside(start, "replay_buffer")
        if args.resume is not None and hasattr(model, "load_replay_buffer"):
            if not buffer.exists():  # an off-policy run goes on from the transitions it had gathered
                raise FileNotFoundError(f"no replay buffer beside {start} (looked for {buffer})")
            model.load_replay_buffer(buffer)
    else:
        venv = VecNormalize(venv, gamma=gamma, **normalize)
        model = algorithm(policy, venv, seed=args.seed, device="cpu", verbose=0, tensorboard_log=str(out / "tb"), **hp)
    # the training-time log gets a row every PPO rollout, and as often for off-policy runs
    # (whose "rollout" is one environment step)
    log_every = hp.get("n_steps", 256) * n_envs
    eval_env = VecNormalize(eval_env, training=False, norm_reward=False, gamma=gamma, **{k: v for k, v in normalize.items() if k != "norm_reward"})

    class TimedEval(EvalCallback):
        """EvalCallback that adds up the wall time it spends."""

        seconds = 0.0

        def _on_step(self) -> bool:
            t = time.perf_counter()
            try:
                return super()._on_step()
            finally:
                self.seconds += time.perf_counter() - t

    class WallClock(BaseCallback):
        """Training time (wall time less the evaluations'): logged at the end of every
        rollout, and the run stops at --max-wall-time."""

        def __init__(self):
            super().__init__()
            self.log, self.stopped, self.logged_at = [], False, None

        def _on_training_start(self) -> None:
            self.t0 = time.perf_counter()

        def elapsed(self) -> float:
            return time.perf_counter() - self.t0 - eval_cb.seconds

        def _on_step(self) -> bool:
            if args.max_wall_time is not None and self.elapsed() >= args.max_wall_time:
                self.stopped = True
                return False
            return True

        def _on_rollout_end(self) -> None:
            if self.logged_at is None or self.num_timesteps - self.logged_at >= log_every:
                self.logged_at = int(self.num_timesteps)
                self.log.append([self.logged_at, round(self.elapsed(), 3)])

    class SaveBestStatistics(BaseCallback):
        """Saves the VecNormalize statistics beside each new best model."""

        def _on_step(self) -> bool:
            with atomic_path(out / "best_vecnormalize.pkl") as tmp:
                venv.save(tmp)
            return True

    eval_cb = TimedEval(eval_env, n_eval_episodes=args.eval_episodes, eval_freq=max(args.eval_freq // n_envs, 1),
                           log_path=str(out), best_model_save_path=str(out), deterministic=True,
                           callback_on_new_best=SaveBestStatistics(), verbose=0)
    ckpt_cb = CheckpointCallback(save_freq=max(args.checkpoint_freq // n_envs, 1), save_path=str(out / "checkpoints"),
                                 name_prefix=args.algo, save_vecnormalize=True, save_replay_buffer=hasattr(model, "replay_buffer"))
    if args.init_from is not None:
        model.num_timesteps = 0
    remaining = timesteps - model.num_timesteps
    if remaining <= 0:
        raise ValueError(f"--timesteps={timesteps} is not above the checkpoint's {model.num_timesteps} steps")
    clock = WallClock()
    t0 = time.perf_counter()
    try:
        model.learn(total_timesteps=remaining, callback=CallbackList([clock, ckpt_cb, eval_cb]), tb_log_name=f"{args.algo}_seed{args.seed}",
                    reset_num_timesteps=args.resume is None, progress_bar=not args.no_progress)
    finally:
        wall = time.perf_counter() - t0
        with atomic_path(out / "model.zip") as tmp:
            model.save(tmp)
        with atomic_path(out / "vecnormalize.pkl") as tmp:
            venv.save(tmp)
        venv.close()
        eval_env.close()
    best = float(eval_cb.best_mean_reward)
    record = {
        "env_id": args.env_id, "algo": args.algo, "seed": args.seed, "timesteps": int(model.num_timesteps),
        "wall_time_s": wall, "evaluation_time_s": eval_cb.seconds, "training_time_s": wall - eval_cb.seconds,
        "max_wall_time_s": args.max_wall_time, "stopped_by_wall_time": clock.stopped,
        "training_time_at_steps": clock.log, "n_envs": n_envs, "numba_threads_per_env": threads, "vec_env": args.vec_env,
        "env_kwargs": env_kwargs, "hyperparams": {k: (repr(v) if callable(v) else v) for k, v in hp.items()},
        "policy": policy, "normalize": normalize, "hyperparams_file": str(args.hyperparams),
        "resumed_from": str(args.resume) if args.resume else None,
        "initialised_from": str(args.init_from) if args.init_from else None,
        "best_eval_mean_reward": best if best != float("-inf") else None,
        "allow_dirty": bool(args.allow_dirty), "machine": machine(), "command": " ".join(sys.argv),
        **source,
    }
    write_json(out / "run.json", record)
    return record


def main(argv=None) -> int:
    args = parse_args(argv)
    record = train(args)
    print(f"trained {record['timesteps']} steps in {record['wall_time_s']:.0f} s -> {args.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
