"""Merge evaluation JSONs (agents.evaluate, agents.baselines) into one table.

    python -m agents.report agents/results/ppo_seed*/evaluation.json agents/results/baselines.json \
        --json agents/results/evaluation.json

Refuses files evaluated on different seeds or tasks (fidelity, gusts, mass variation): the
rows of one table differ only in the policy and how it meets the task (its decision interval).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path


# how a policy meets the task, which may differ between the rows of one table
AGENT_INTERFACE = ("control_interval_steps", "shaping_gamma", "max_flight_time_s")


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


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("files", nargs="+", type=Path)
    p.add_argument("--json", type=Path, default=None)
    args = p.parse_args(argv)
    from rotor_gym.evaluation import format_table
    from rotor_gym.io.files import write_json

    merged = merge(args.files)
    nan = float("nan")
    rows = {k: {q: (nan if v is None else v) for q, v in r["summary"].items()} for k, r in merged["results"].items()}
    print(format_table(rows))
    if args.json is not None:
        write_json(args.json, merged)
    return 0 if all(math.isfinite(r["success_rate"]) for r in rows.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
