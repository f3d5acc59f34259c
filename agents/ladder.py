"""Training across fidelities: PPO pre-trained on the bemt twin and fine-tuned on a vortex preset,
against PPO trained on that preset alone for the same training time.

    python -m agents.ladder run --seed 0 --budget 600 --out agents/results/ladder_seed0
    python -m agents.ladder report agents/results/ladder_seed* --json agents/results/ladder.json \\
        --plot agents/results/ladder.png

`run` trains three PPO policies with agents.train, one after the other so that each has the
machine to itself, all on RotorGroundEffect-v1 (8 solver steps a decision):

    OUT/bemt       on fidelity="bemt" for --bemt-timesteps decisions, taking W seconds
    OUT/fine_tune  from OUT/bemt's final model and its observation statistics, on --fidelity
                   (the registered preset) for --budget - W seconds
    OUT/vortex     from scratch on --fidelity for --budget seconds

"Seconds" are agents.train's training time: the wall time of learning (rollouts and updates),
without the training-time evaluations and without the start-up (kernels loaded from the
numba cache, the hover wake of each worker), which both vortex runs pay alike. Then it
evaluates, on --episodes seeds from 1000 (agents.evaluate, two processes at a time, one numba
thread each): the bemt policy on the vortex preset (zero-shot transfer) and on bemt (what it
learnt), the fine-tuned and the vortex-only final models, and writes OUT/ladder.json.

`report` gathers several seeds' ladder.json into one table with the mean and spread across
seeds (agents.report.across_seeds), gives each arm's training time to its first training-time
evaluation in which every episode landed softly (bemt pre-training included), and plots the
training-time success rate of every run against training time, the fine-tuning curves
starting where their bemt pre-training ended.
"""

from __future__ import annotations

import argparse
import json
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from agents.common import evaluate_run, train_run
from rotor_gym.fidelity import ENV_FIDELITIES

LONG_RUN = 10_000_000  # decisions: the runs stop on their training time, never on this

# evaluation rows: (name, run directory, fidelity evaluated on (None: --fidelity))
EVALUATIONS = (("bemt_zero_shot", "bemt", None), ("bemt_on_bemt", "bemt", "bemt"),
               ("fine_tune", "fine_tune", None), ("vortex", "vortex", None))


def run(args) -> dict:
    from rotor_gym.io.files import write_json

    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    common = ["--seed", str(args.seed), "--no-progress", "--eval-freq", str(args.eval_freq),
              "--eval-episodes", str(args.eval_episodes)] + (["--allow-dirty"] if args.allow_dirty else [])
    for flag, value in (("--n-envs", args.n_envs), ("--n-steps", args.n_steps)):
        if value is not None:
            common += [flag, str(value)]
    runs = {"bemt": train_run(common + ["--fidelity", "bemt", "--timesteps", str(args.bemt_timesteps),
                                     "--out", str(out / "bemt")])}
    pre = runs["bemt"]["training_time_s"]
    if pre >= args.budget:
        raise SystemExit(f"ladder: the bemt pre-training took {pre:.0f} s, not less than --budget={args.budget:g} s; "
                         "give a larger budget or fewer --bemt-timesteps")
    runs["fine_tune"] = train_run(common + ["--fidelity", args.fidelity, "--timesteps", str(LONG_RUN),
                                         "--max-wall-time", str(args.budget - pre), "--out", str(out / "fine_tune"),
                                         "--init-from", str(out / "bemt" / "model.zip")])
    runs["vortex"] = train_run(common + ["--fidelity", args.fidelity, "--timesteps", str(LONG_RUN),
                                      "--max-wall-time", str(args.budget), "--out", str(out / "vortex")])
    jobs = [(name, out / d / "model.zip", fid or args.fidelity) for name, d, fid in EVALUATIONS]
    with ThreadPoolExecutor(max_workers=args.parallel) as pool:
        records = list(pool.map(lambda j: evaluate_run(*j, args.episodes, out / f"evaluation_{j[0]}.json"), jobs))
    evaluations = {name: {"fidelity": fid, "seeds": rec["seeds"], "summary": rec["results"][name]["summary"]}
                   for (name, _, fid), rec in zip(jobs, records)}
    keep = ("timesteps", "training_time_s", "evaluation_time_s", "wall_time_s", "stopped_by_wall_time",
            "env_kwargs", "initialised_from", "git_commit", "git_dirty", "machine", "training_time_at_steps")
    record = {"seed": args.seed, "budget_s": args.budget, "fidelity": args.fidelity,
              "bemt_timesteps": args.bemt_timesteps, "command": " ".join(sys.argv),
              "runs": {k: {q: r.get(q) for q in keep} for k, r in runs.items()}, "evaluations": evaluations}
    write_json(out / "ladder.json", record)
    return record


def _curve(run_dir: Path, offset: float = 0.0):
    """(training time, success rate) of a run's training-time evaluations; empty for a run
    that stopped before its first."""
    import numpy as np

    if not (run_dir / "evaluations.npz").exists():
        return np.empty(0), np.empty(0)
    ev = np.load(run_dir / "evaluations.npz")
    log = np.array(json.loads((run_dir / "run.json").read_text())["training_time_at_steps"], dtype=float)
    t = np.interp(ev["timesteps"], log[:, 0], log[:, 1]) + offset
    return t, ev["successes"].mean(axis=1)


def first_full_success_s(d: Path, rec: dict) -> dict:
    """Training time (s, pre-training included) to each arm's first training-time evaluation
    with every episode a soft landing (d: a run's directory, rec: its ladder.json); None if it
    never had one."""
    pre = rec["runs"]["bemt"]["training_time_s"]
    out = {}
    for name, offset in (("vortex", 0.0), ("fine_tune", pre)):
        t, s = _curve(d / name, offset)
        hits = t[s >= 1.0]
        out[name] = float(hits[0]) if hits.size else None
    return out


def plot(records: dict, path) -> None:
    """records: {run directory: its ladder.json}."""
    import matplotlib

    matplotlib.use("Agg")  # only in this plotting helper, which always writes a file
    import matplotlib.pyplot as plt

    from rotor_gym.io.files import save_figure

    fig, ax = plt.subplots(figsize=(7, 4))
    for i, (d, rec) in enumerate(records.items()):
        pre = rec["runs"]["bemt"]["training_time_s"]
        for name, colour, offset in (("vortex", "C0", 0.0), ("fine_tune", "C1", pre)):
            t, s = _curve(d / name, offset)
            ax.plot(t, s, color=colour, lw=1, marker=".", alpha=0.8,
                    label=_label(name) if i == 0 else None)
        t, s = _curve(d / "bemt")
        ax.plot(t, s, color="C1", lw=0.8, ls="--", alpha=0.6, label="bemt pre-training, on bemt" if i == 0 else None)
        ax.plot([pre], [rec["evaluations"]["bemt_zero_shot"]["summary"]["success_rate"]], "s", color="C1", mfc="none",
                label="bemt policy on the vortex preset (zero-shot, evaluation seeds)" if i == 0 else None)
        ax.axvline(pre, color="C1", lw=0.5, ls=":")
    ax.set_xlabel("training time, s (bemt pre-training included)")
    ax.set_ylabel("success rate, training-time evaluations")
    ax.set_ylim(-0.05, 1.05)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    save_figure(fig, path)


def _label(name: str) -> str:
    return {"vortex": "vortex preset only", "fine_tune": "bemt, then fine-tuned on the vortex preset"}[name]


def report(args) -> dict:
    from agents.report import across_seeds, print_summary
    from rotor_gym.evaluation import finite_or_none
    from rotor_gym.io.files import write_json

    records = {d: json.loads((d / "ladder.json").read_text()) for d in args.dirs}
    rows, seeds, sources = {}, None, {}
    for d, rec in records.items():
        for name, ev in rec["evaluations"].items():
            if seeds is None:
                seeds = ev["seeds"]
            elif ev["seeds"] != seeds:
                raise ValueError(f"{d} was evaluated on seeds {ev['seeds']}, the others on {seeds}")
            rows[f"{name}_seed{rec['seed']}"] = {"summary": ev["summary"], "fidelity": ev["fidelity"]}
        sources[str(d)] = {"budget_s": rec["budget_s"], "command": rec["command"],
                           "git_commit": rec["runs"]["vortex"]["git_commit"],
                           "first_full_success_s": first_full_success_s(d, rec),
                           "timesteps": {k: r["timesteps"] for k, r in rec["runs"].items()},
                           "training_time_s": {k: r["training_time_s"] for k, r in rec["runs"].items()}}
    merged = {"seeds": seeds, "results": rows, "across_seeds": across_seeds(rows), "sources": sources}
    print_summary(rows, merged["across_seeds"])
    for d, src in sources.items():
        print(f"{d}: first evaluation with every episode soft, training time (s): "
              + ", ".join(f"{k} {'never' if v is None else f'{v:.0f}'}" for k, v in src["first_full_success_s"].items()))
    if args.json is not None:
        write_json(args.json, finite_or_none(merged))  # a mean over a None (no landing) is NaN
    if args.plot is not None:
        plot(records, args.plot)
    return merged


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="pre-train on bemt, fine-tune, train vortex-only, evaluate")
    r.add_argument("--seed", type=int, default=0)
    r.add_argument("--budget", type=float, default=600.0, help="training time of each arm, seconds")
    r.add_argument("--bemt-timesteps", type=int, default=50_000, help="decisions of bemt pre-training")
    r.add_argument("--fidelity", default="default", choices=[f for f in ENV_FIDELITIES if f != "bemt"],
                   help="the vortex preset (default: the registered environment's)")
    r.add_argument("--episodes", type=int, default=100, help="evaluation episodes per policy")
    r.add_argument("--eval-freq", type=int, default=2_500, help="training-time evaluations every this many decisions")
    r.add_argument("--eval-episodes", type=int, default=5)
    r.add_argument("--n-envs", type=int, default=None, help="workers per run (default: the yml's)")
    r.add_argument("--n-steps", type=int, default=None, help="rollout length per worker (default: the yml's)")
    r.add_argument("--parallel", type=int, default=2, help="evaluations run at a time")
    r.add_argument("--allow-dirty", action="store_true")
    r.add_argument("--out", type=Path, required=True)
    q = sub.add_parser("report", help="merge several seeds' ladder.json")
    q.add_argument("dirs", nargs="+", type=Path)
    q.add_argument("--json", type=Path, default=None)
    q.add_argument("--plot", type=Path, default=None, help="PNG of success rate against training time")
    args = p.parse_args(argv)
    if args.command == "run":
        for name in ("budget", "bemt_timesteps", "episodes", "eval_freq", "eval_episodes", "parallel"):
            if not getattr(args, name) > 0:
                p.error(f"--{name.replace('_', '-')}={getattr(args, name)} must be > 0")
        run(args)
    else:
        report(args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
