"""Hyperparameter search through rl-zoo3's Optuna route (needs `pip install -e ".[zoo]"`).

    python -m agents.tune --algo ppo --fidelity bemt --trials 30 --timesteps 50000 \\
        --out agents/results/optuna/ppo_bemt

runs `rl_zoo3.train -optimize` on RotorGroundEffect-v1 with agents/hyperparams/<algo>.yml as
the base (what the search does not sample is the shipped value), this task's search space
(below) in place of rl-zoo3's generic one, TPE sampling and median pruning, and writes into --out:

    study.log            the Optuna study (JournalStorage): resume by running the same command
    trials/trial_N/      rl-zoo3's evaluation log of each trial
    logs/                rl-zoo3's own logs and its CSV report of the trials
    search.json          command, commit, machine, the space, every trial (state, value,
                         parameters, intermediate values, time) and the best one
    search.png           the trials' objectives against the shipped trials' (--replot draws
                         it again from search.json)
    best.yml             the best trial's hyperparameters in rl-zoo3 format, keyed by the env
                         id and with the yml's own fidelity, for `agents.train --hyperparams`

Seeds: the search's environments are seeded from --seed (default 20000: the training
workers are 0.., the evaluation callback 10000.., the evaluation 1000..1099, so the search
never sees an evaluation seed). Its objective is rl-zoo3's: the mean return of the last
evaluation (--eval-episodes episodes, deterministic policy) after --timesteps decisions.
The first trials (--shipped-trials, default 2) are the shipped hyperparameters, queued: the
search is measured against them, and their spread is the objective's noise where training is
not repeatable (PPO's two gave 90.8 and 70.8; SAC's two gave the same bits, so one is enough).

Two processes may work on one study (the journal takes both): give each its own --seed,
which seeds rl-zoo3's sampler as well as the environments; with the same seed they sample
the same hyperparameters and repeat each other's trials.

Why a space of its own: rl-zoo3's PPO sampler replaces the whole policy_kwargs (so the
shipped log_std_init -1, which keeps the first collective jumps small, would be lost), and
spans gamma down to 0.97 and rollouts of 4096 decisions, longer than a training run's
evaluation interval here. The space below keeps the rollout, minibatch, epochs, discount
and step size within a factor of 2-3 of the shipped values, spans the entropy bonus from
none (1e-8) to 1e-2, and samples log_std_init and the width of the networks. As in any
rl-zoo3 search, VecNormalize's reward scaling keeps the yml's gamma in every trial.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from agents.common import ALGORITHMS, ENV_ID, hyperparams_file, limit_threads, load_hyperparams, machine, provenance
from rotor_gym.fidelity import ENV_FIDELITIES

SEARCH_SEED = 20_000


def study_name(algo: str) -> str:
    """The Optuna study's name in the journal (rl-zoo3's --study-name)."""
    return f"{algo}-{ENV_ID}"


def sample_ppo(trial, n_actions: int, n_envs: int, additional_args: dict) -> dict:
    """PPO's space: rollout, minibatch, epochs, discount, GAE, step size, clipping, entropy,
    the initial action noise and the network width."""
    n_steps = trial.suggest_categorical("n_steps", [128, 256, 512])
    batch_size = trial.suggest_categorical("batch_size", [32, 64, 128])
    width = trial.suggest_categorical("net_width", [64, 128])
    return {
        "n_steps": n_steps,
        "batch_size": min(batch_size, n_steps * n_envs),
        "n_epochs": trial.suggest_categorical("n_epochs", [5, 10, 20]),
        "gamma": trial.suggest_categorical("gamma", [0.98, 0.99, 0.995]),
        "gae_lambda": trial.suggest_categorical("gae_lambda", [0.9, 0.95, 0.98]),
        "learning_rate": trial.suggest_float("learning_rate", 1e-4, 1e-3, log=True),
        "clip_range": trial.suggest_categorical("clip_range", [0.1, 0.2, 0.3]),
        "ent_coef": trial.suggest_float("ent_coef", 1e-8, 1e-2, log=True),
        "policy_kwargs": {"log_std_init": trial.suggest_float("log_std_init", -2.0, 0.0),
                          "net_arch": {"pi": [width, width], "vf": [width, width]}},
    }


def sample_sac(trial, n_actions: int, n_envs: int, additional_args: dict) -> dict:
    """SAC's space: step size, minibatch, discount, target averaging, updates per step,
    warm-up and the network width."""
    width = trial.suggest_categorical("net_width", [64, 256])
    return {
        "learning_rate": trial.suggest_float("learning_rate", 1e-4, 1e-3, log=True),
        "batch_size": trial.suggest_categorical("batch_size", [128, 256, 512]),
        "gamma": trial.suggest_categorical("gamma", [0.98, 0.99, 0.995]),
        "tau": trial.suggest_categorical("tau", [0.005, 0.01, 0.02]),
        "gradient_steps": trial.suggest_categorical("gradient_steps", [1, 2]),
        "learning_starts": trial.suggest_categorical("learning_starts", [1000, 5000]),
        "policy_kwargs": {"net_arch": [width, width]},
    }


SAMPLERS = {"ppo": sample_ppo, "sac": sample_sac}


class _Recorder:
    """A trial that answers every suggestion with its first choice or lower bound and keeps
    what it was offered: the space of a sampler, read without Optuna."""

    def __init__(self):
        self.space = {}

    def suggest_categorical(self, name, choices):
        self.space[name] = ("categorical", tuple(choices))
        return choices[0]

    def suggest_float(self, name, low, high, log=False):
        self.space[name] = ("float", (low, high))
        return low


def space(algo: str) -> dict:
    """{parameter: ("categorical", choices) or ("float", (low, high))} of the algorithm's sampler."""
    recorder = _Recorder()
    SAMPLERS[algo](recorder, 1, 2, {})
    return recorder.space


def shipped_point(algo: str) -> dict:
    """The shipped hyperparameters (agents/hyperparams/<algo>.yml) as a point of the space,
    a float clamped into its range (PPO's ent_coef 0 becomes the floor, 1e-8)."""
    hp = load_hyperparams(algo=algo)
    values = {**hp, **hp.get("policy_kwargs", {})}
    arch = hp["policy_kwargs"]["net_arch"]
    values["net_width"] = (arch["pi"] if isinstance(arch, dict) else arch)[0]
    point = {}
    for name, (kind, dom) in space(algo).items():
        value = values[name]
        if kind == "categorical":
            if value not in dom:
                raise ValueError(f"shipped {name}={value!r} is not one of the search's choices {dom}")
        else:
            value = min(max(float(value), dom[0]), dom[1])
        point[name] = value
    return point


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--algo", choices=ALGORITHMS, default="ppo")
    p.add_argument("--fidelity", choices=ENV_FIDELITIES, default=None, help="default: the yml's env_kwargs")
    p.add_argument("--trials", type=int, default=30, help="trials in all (a resumed study counts those it has)")
    p.add_argument("--timesteps", type=int, default=50_000, help="decisions a trial trains for")
    p.add_argument("--evaluations", type=int, default=4, help="evaluations a trial (the pruner's checkpoints)")
    p.add_argument("--eval-episodes", type=int, default=10)
    p.add_argument("--startup-trials", type=int, default=8, help="random trials before TPE and before any pruning")
    p.add_argument("--shipped-trials", type=int, default=2,
                   help="trials of the shipped hyperparameters queued first (two: their spread is the objective's noise)")
    p.add_argument("--seed", type=int, default=SEARCH_SEED)
    p.add_argument("--threads", type=int, default=None, help="numba threads (default: the cores)")
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--allow-dirty", action="store_true", help="search from a tree with uncommitted changes (recorded)")
    p.add_argument("--replot", action="store_true", help="only draw OUT/search.png again from OUT/search.json")
    args = p.parse_args(argv)
    for name in ("trials", "timesteps", "evaluations", "eval_episodes"):
        if getattr(args, name) < 1:
            p.error(f"--{name.replace('_', '-')}={getattr(args, name)} must be >= 1")
    for name in ("startup_trials", "shipped_trials"):
        if getattr(args, name) < 0:
            p.error(f"--{name.replace('_', '-')}={getattr(args, name)} must be >= 0")
    if 1000 - 2 < args.seed < 1100:  # the search seeds its two workers seed, seed + 1
        p.error(f"--seed={args.seed}: the search's seeds would meet the evaluation seeds 1000..1099")
    return args


def zoo_argv(args, study: Path) -> list[str]:
    """rl_zoo3.train's command line for this search."""
    argv = ["--algo", args.algo, "--env", ENV_ID, "--gym-packages", "rotor_gym",
            "--conf-file", str(hyperparams_file(args.algo)), "-optimize",
            "--max-total-trials", str(args.trials), "--n-trials", str(args.trials),
            "--n-timesteps", str(args.timesteps), "--n-evaluations", str(args.evaluations),
            "--eval-episodes", str(args.eval_episodes), "--n-startup-trials", str(args.startup_trials),
            "--sampler", "tpe", "--pruner", "median", "--seed", str(args.seed), "--num-threads", "1",
            "--storage", str(study), "--study-name", study_name(args.algo),
            "--log-folder", str(args.out / "logs"), "--optimization-log-path", str(args.out / "trials"),
            "--no-optim-plots", "--verbose", "1"]
    if args.fidelity is not None:
        argv += ["--env-kwargs", f"fidelity:'{args.fidelity}'"]
    return argv


def summary(study, args, argv: list[str], source: dict) -> dict:
    """search.json: what ran and every trial of the study."""
    from optuna.trial import TrialState

    trials = [{"number": t.number, "state": t.state.name, "value": t.value, "params": t.params,
               "shipped": bool(t.user_attrs.get("shipped", False)),
               "intermediate_values": {str(k): v for k, v in sorted(t.intermediate_values.items())},
               "duration_s": t.duration.total_seconds() if t.duration is not None else None}
              for t in study.trials]
    complete = [t for t in study.trials if t.state == TrialState.COMPLETE]
    best = max(complete, key=lambda t: t.value) if complete else None
    return {"algo": args.algo, "env_id": ENV_ID, "fidelity": args.fidelity, "timesteps_per_trial": args.timesteps,
            "evaluations_per_trial": args.evaluations, "eval_episodes": args.eval_episodes,
            "startup_trials": args.startup_trials, "seed": args.seed, "sampler": "TPE (multivariate)",
            "pruner": "median", "objective": "mean return of the trial's last evaluation",
            "base_hyperparams_file": str(hyperparams_file(args.algo)),
            "space": {name: [kind, list(dom)] for name, (kind, dom) in space(args.algo).items()},
            "counts": {s.name: sum(t.state == s for t in study.trials) for s in TrialState},
            "best": None if best is None else {"number": best.number, "value": best.value, "params": best.params},
            "shipped_point": shipped_point(args.algo),
            "shipped_values": [t.value for t in complete if t.user_attrs.get("shipped", False)],
            "trials": trials, "rl_zoo3_argv": argv, "command": " ".join(sys.argv), "machine": machine(),
            "allow_dirty": bool(args.allow_dirty), **source}


def best_yml(best: dict, algo: str) -> str:
    """The best trial (search.json's "best") over the shipped file's entry, in rl-zoo3 format."""
    import optuna
    import yaml

    hp = load_hyperparams(algo=algo)
    sampled = SAMPLERS[algo](optuna.trial.FixedTrial(best["params"]), 1, int(hp["n_envs"]), {})
    policy_kwargs = {**hp.get("policy_kwargs", {}), **sampled.pop("policy_kwargs")}
    hp.update(sampled)
    hp["policy_kwargs"] = repr(policy_kwargs)
    hp["normalize"] = repr(hp["normalize"])
    head = (f"# The best trial ({best['number']}, objective {best['value']:.2f}) of the search in search.json beside this\n"
            f"# file, over {hyperparams_file(algo).name}; written by agents.tune.\n")
    return head + yaml.safe_dump({ENV_ID: hp}, sort_keys=False)


def plot(record: dict, path) -> None:
    """search.png: each trial's objective (pruned trials at their last evaluation), the
    shipped trials marked and their range shaded, and the best so far."""
    import matplotlib

    matplotlib.use("Agg")  # only in this plotting helper, which always writes a file
    import matplotlib.pyplot as plt

    from rotor_gym.io.files import save_figure

    def last(t):
        values = list(t["intermediate_values"].values())
        return t["value"] if t["value"] is not None else (values[-1] if values else None)

    fig, ax = plt.subplots(figsize=(7, 3.8))
    shipped = record["shipped_values"]
    if shipped:
        ax.axhspan(min(shipped), max(shipped), color="0.85", label="shipped hyperparameters' range")
    for state, marker, label in (("COMPLETE", "o", "complete"), ("PRUNED", "x", "pruned (last evaluation)")):
        pts = [(t["number"], last(t)) for t in record["trials"]
               if t["state"] == state and not t["shipped"] and last(t) is not None]
        if pts:
            ax.plot(*zip(*pts), marker, color="C0", ls="none", label=label)
    ax.plot([t["number"] for t in record["trials"] if t["shipped"]], [t["value"] for t in record["trials"] if t["shipped"]],
            "s", color="C3", ls="none", label="shipped hyperparameters")
    best, running = float("-inf"), []
    for t in record["trials"]:
        if t["state"] == "COMPLETE":
            best = max(best, t["value"])
        running.append(best)
    ax.step(range(len(running)), running, where="post", color="C1", label="best so far")
    ax.set(xlabel="trial", ylabel="objective (mean return, last evaluation)",
           title=f"{record['algo'].upper()} search on {record['env_id']} ({record['fidelity'] or 'yml preset'}), "
                 f"{record['timesteps_per_trial']} decisions a trial")
    ax.legend(fontsize=7, loc="lower right")
    save_figure(fig, path)


def main(argv=None) -> int:
    args = parse_args(argv)
    if args.replot:
        import json

        plot(json.loads((args.out / "search.json").read_text()), args.out / "search.png")
        return 0
    try:
        import optuna
        from rl_zoo3 import hyperparams_opt
        from rl_zoo3 import train as zoo_train
    except ImportError as exc:
        raise SystemExit(f"agents.tune needs rl-zoo3 and Optuna: pip install -e \".[zoo]\" ({exc})")
    from rotor_gym.io.files import atomic_path, write_json

    env_kwargs = {} if args.fidelity is None else {"fidelity": args.fidelity}
    source = provenance(env_kwargs)
    if source["git_dirty"] and not args.allow_dirty:
        raise SystemExit("tune: the source tree has uncommitted changes; commit them, or pass --allow-dirty (recorded)")
    limit_threads(1, args.threads)
    args.out.mkdir(parents=True, exist_ok=True)
    study_path = args.out / "study.log"
    # rl-zoo3 looks the sampler up by the algorithm's name when each trial starts
    hyperparams_opt.HYPERPARAMS_SAMPLER[args.algo] = SAMPLERS[args.algo]
    storage = optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(str(study_path)))
    study = optuna.create_study(study_name=study_name(args.algo), storage=storage, direction="maximize",
                                load_if_exists=True)
    if not study.trials:  # a new study: the shipped configuration first, rl-zoo3 runs queued trials before sampling
        for _ in range(args.shipped_trials):
            study.enqueue_trial(shipped_point(args.algo), user_attrs={"shipped": True})
    argv = zoo_argv(args, study_path)
    saved, sys.argv = sys.argv, ["rl_zoo3.train", *argv]
    try:
        zoo_train.train()
    finally:
        sys.argv = saved
    record = summary(study, args, argv, source)  # the journal is read again: the trials rl-zoo3 ran
    write_json(args.out / "search.json", record)
    plot(record, args.out / "search.png")
    if record["best"] is not None:
        with atomic_path(args.out / "best.yml") as tmp:
            Path(tmp).write_text(best_yml(record["best"], args.algo))
    print(f"tune: {len(study.trials)} trials -> {args.out / 'search.json'}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
