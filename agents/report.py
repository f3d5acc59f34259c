"""Merge evaluation JSONs (agents.evaluate, agents.baselines) into one table, with the mean and
standard deviation across training seeds, and plot the learning curves of several runs.

    python -m agents.report agents/results/ppo_seed*/evaluation.json agents/results/baselines.json \
        --json agents/results/evaluation.json --curves agents/results/learning_curves.png

Refuses files evaluated on different seeds or tasks (fidelity, gusts, mass variation): the
rows of one table differ only in the policy and how it meets the task (its decision interval).
Rows named ALGO_seedN (and ALGO_seedN_best, ALGO_seedN_VARIANT such as ppo_seed0_gusts) are
one algorithm's training seeds: their summaries are also given as mean +- standard deviation
(ddof 1) across the seeds of each group (ALGO, ALGO_best, ALGO_VARIANT). --curves reads the
evaluations.npz beside each run's evaluation file (the training-time evaluations of SB3's
EvalCallback) and draws every seed's success rate and return against training steps with
each group's mean and its +- one standard deviation band.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from pathlib import Path

from agents.common import AGENT_INTERFACE

# ALGO_seedN, ALGO_seedN_best, ALGO_seedN_VARIANT (e.g. ppo_seed0_gusts): group ALGO + suffix
SEED_ROW = re.compile(r"^(?P<algo>.+?)_seed(?P<seed>\d+)(?P<kind>_\w+)?$")
SEED_METRICS = ("success_rate", "touchdown_speed_mean_m_s", "return_mean", "time_to_land_mean_s")


def _task(record) -> dict:
    """The task a record was evaluated on: fidelity and LandingConfig changes, without the
    agent's interface (decision interval, shaping, time limit)."""
    kwargs = record.get("env_kwargs") or {"fidelity": record["fidelity"]}
    return {k: v for k, v in kwargs.items() if k not in AGENT_INTERFACE}


def merge(paths) -> dict:
    results, seeds, fidelity, task, sources = {}, None, None, None, {}
    for path in paths:
        record = json.loads(Path(path).read_text())
        if seeds is None:
            seeds, fidelity, task = record["seeds"], record["fidelity"], _task(record)
        elif record["seeds"] != seeds or _task(record) != task:
            raise ValueError(f"{path} was evaluated on seeds {record['seeds']} with {_task(record)}, "
                             f"the others on seeds {seeds} with {task}")
        for name, result in record["results"].items():
            if name in results:
                raise ValueError(f"policy name {name!r} appears twice (in {sources[name]} and {path})")
            results[name] = result
            sources[name] = {"file": str(path), "command": record.get("command"), "model": record.get("model")}
    return {"seeds": seeds, "fidelity": fidelity, "task": task, "results": results, "sources": sources}


def across_seeds(results: dict) -> dict:
    """{"ALGO", "ALGO_best" or "ALGO_VARIANT": {"seeds": [...], metric: {"mean", "std"}}} over
    the rows named ALGO_seedN[_best or _VARIANT] (two seeds at least; std with ddof 1)."""
    import numpy as np

    groups: dict = {}
    for name, result in results.items():
        m = SEED_ROW.match(name)
        if m:
            groups.setdefault(m["algo"] + (m["kind"] or ""), []).append((int(m["seed"]), result["summary"]))
    out = {}
    for group, rows in sorted(groups.items()):
        if len(rows) < 2:
            continue
        rows.sort()
        entry = {"seeds": [seed for seed, _ in rows]}
        for metric in SEED_METRICS:
            values = np.array([np.nan if r.get(metric) is None else r[metric] for _, r in rows], dtype=float)
            entry[metric] = {"mean": float(values.mean()), "std": float(values.std(ddof=1))}
        out[group] = entry
    return out


def print_summary(results: dict, across: dict) -> dict:
    """Prints the table of results ({name: {"summary": ...}}; None as n/a) and the lines of
    across_seeds; returns the rows as printed (None as NaN)."""
    from rotor_gym.evaluation import format_table

    nan = float("nan")
    rows = {k: {q: (nan if v is None else v) for q, v in r["summary"].items()} for k, r in results.items()}
    print(format_table(rows))
    for group, entry in across.items():
        print(f"{group} over seeds {entry['seeds']}: " + ", ".join(
            f"{m} {entry[m]['mean']:.4g} +- {entry[m]['std']:.2g}" for m in SEED_METRICS))
    return rows


def decision_interval(run_dir) -> int:
    """Solver steps a decision of the run in run_dir (its run.json: the registered env id's
    control_interval_steps, or the one it was trained with)."""
    import gymnasium as gym

    import rotor_gym  # noqa: F401  registers the env ids

    run = json.loads((Path(run_dir) / "run.json").read_text())
    return int({**gym.spec(run["env_id"]).kwargs, **(run.get("env_kwargs") or {})}.get("control_interval_steps", 1))


def curve_groups(run_dirs, solver_steps: bool = False) -> dict:
    """{group: [(training steps, success rate, mean return) of each run]} from the
    evaluations.npz in each run directory; runs of one algorithm and variant share a group
    (ppo_seed0, ppo_seed1: "ppo"; ppo_seed0_gusts: "ppo_gusts"). Steps are decisions, or with
    solver_steps solver steps (decisions x the run's decision interval: flight time)."""
    import numpy as np

    groups: dict = {}
    for d in run_dirs:
        m = SEED_ROW.match(Path(d).name)
        group = m["algo"] + (m["kind"] or "") if m else Path(d).name
        ev = np.load(Path(d) / "evaluations.npz")
        steps = ev["timesteps"] * (decision_interval(d) if solver_steps else 1)
        groups.setdefault(group, []).append((steps, ev["successes"].mean(axis=1), ev["results"].mean(axis=1)))
    return groups


def plot_learning_curves(run_dirs, path, solver_steps: bool = False) -> None:
    """Success rate and mean return of the training-time evaluations (evaluations.npz in each
    run directory) against training steps: every run, and per group of runs (one algorithm
    and variant, the directories named ALGO_seedN[_VARIANT]) their mean and +- one standard
    deviation where all of the group's runs were evaluated (PNG, written atomically); against
    decisions, or solver steps (curve_groups)."""
    import matplotlib

    matplotlib.use("Agg")  # only in this plotting helper, which always writes a file
    import matplotlib.pyplot as plt
    import numpy as np

    from rotor_gym.io.files import save_figure

    groups = curve_groups(run_dirs, solver_steps)
    if not groups:
        raise ValueError("no runs to plot")
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    for ax, k, label in ((axes[0], 1, "success rate (training-time evaluations)"), (axes[1], 2, "mean return")):
        for colour, (group, curves) in zip(plt.rcParams["axes.prop_cycle"].by_key()["color"] * 4, groups.items()):
            for curve in curves:
                ax.plot(curve[0], curve[k], lw=0.7, alpha=0.5, color=colour)
            n = min(len(c[0]) for c in curves)  # where every run of the group was evaluated
            stack = np.array([c[k][:n] for c in curves])
            steps = curves[0][0][:n]
            mean = stack.mean(axis=0)
            std = stack.std(axis=0, ddof=1) if len(curves) > 1 else np.zeros(n)
            ax.plot(steps, mean, color=colour, lw=2, label=f"{group}: mean of {len(curves)} +- 1 std")
            lo, hi = (mean - std, mean + std) if k == 2 else (np.clip(mean - std, 0, 1), np.clip(mean + std, 0, 1))
            ax.fill_between(steps, lo, hi, color=colour, alpha=0.15)
        ax.set_xlabel("training steps (solver steps: flight time)" if solver_steps else
                      "training steps (decisions)")
        ax.ticklabel_format(axis="x", style="sci", scilimits=(0, 0))
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].set_ylim(-0.05, 1.05)  # a rate: its band is clipped to [0, 1]
    axes[0].legend(fontsize=8)
    save_figure(fig, path)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("files", nargs="+", type=Path)
    p.add_argument("--json", type=Path, default=None)
    p.add_argument("--curves", type=Path, default=None,
                   help="plot the learning curves of the runs beside the ALGO_seedN evaluation files here (PNG)")
    p.add_argument("--solver-steps", action="store_true",
                   help="the curves against solver steps (flight time), not decisions: for runs of different decision "
                        "intervals")
    args = p.parse_args(argv)
    from rotor_gym.evaluation import finite_or_none
    from rotor_gym.io.files import write_json

    merged = merge(args.files)
    merged["across_seeds"] = across_seeds(merged["results"])
    rows = print_summary(merged["results"], merged["across_seeds"])
    if args.json is not None:
        write_json(args.json, finite_or_none(merged))  # a mean over a None (no landing) is NaN
    if args.curves is not None:
        runs = [Path(f).parent for f in args.files
                if SEED_ROW.match(Path(f).parent.name) and (Path(f).parent / "evaluations.npz").is_file()]
        plot_learning_curves(sorted(set(runs)), args.curves, args.solver_steps)
    return 0 if all(math.isfinite(r["success_rate"]) for r in rows.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
