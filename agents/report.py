"""Merge evaluation JSONs (agents.evaluate, agents.baselines) into one table.

    python -m agents.report agents/results/ppo_seed*/evaluation.json agents/results/baselines.json \
        --json agents/results/evaluation.json

Refuses files evaluated on different seeds or fidelities: the rows of one table must differ
only in the policy.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path


def merge(paths) -> dict:
    results, seeds, fidelity, sources = {}, None, None, {}
    for path in paths:
        record = json.loads(Path(path).read_text())
        if seeds is None:
            seeds, fidelity = record["seeds"], record["fidelity"]
        elif record["seeds"] != seeds or record["fidelity"] != fidelity:
            raise ValueError(f"{path} was evaluated on seeds {record['seeds']} at fidelity {record['fidelity']!r}, "
                             f"the others on seeds {seeds} at {fidelity!r}")
        for name, result in record["results"].items():
            if name in results:
                raise ValueError(f"policy name {name!r} appears twice (in {sources[name]} and {path})")
            results[name] = result
            sources[name] = {"file": str(path), "command": record.get("command"), "model": record.get("model")}
    return {"seeds": seeds, "fidelity": fidelity, "results": results, "sources": sources}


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
