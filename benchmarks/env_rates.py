"""Environment steps/s at the fidelity presets, the presets' table's protocol.

    python benchmarks/env_rates.py OUT.json [RUNS] [--presets default,fast]

`rotor_gym.fidelity.env_steps_per_s` (RotorGroundEffect-v0, 400 uniformly random actions
drawn before the clock, the median of five blocks) at each preset in turn (by default
`default` then `fast`), RUNS times alternated (default 5), with the numba threads of the
process (all cores unless NUMBA_NUM_THREADS says otherwise). Every run repeats the same
trajectory, so the spread of the runs is the machine's. The record carries the machine, the
source revision and each preset's real-time factor (flight seconds per wall second: the
presets' steps differ).
"""

from __future__ import annotations

import argparse
import statistics
import sys


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("out")
    p.add_argument("runs", nargs="?", type=int, default=5)
    p.add_argument("--presets", default="default,fast", help="comma-separated fidelity presets")
    args = p.parse_args(argv)
    from rotor_gym.bench import machine, source_revision
    from rotor_gym.fidelity import FIDELITIES, env_step_s, env_steps_per_s
    from rotor_gym.io.files import write_json

    presets = [n.strip() for n in args.presets.split(",") if n.strip()]
    for n in presets:
        if n not in FIDELITIES:
            p.error(f"--presets: {n!r} is not a preset ({', '.join(FIDELITIES)})")
    if args.runs < 1:
        p.error(f"runs={args.runs} must be >= 1")
    record = {"command": "python benchmarks/env_rates.py " + " ".join(argv), "machine": machine(),
              "source": source_revision(), "runs": {n: [] for n in presets}}
    for _ in range(args.runs):
        for fidelity in presets:
            rate = env_steps_per_s(fidelity)
            record["runs"][fidelity].append(rate)
            print(f"{fidelity:10s} {rate:7.1f} steps/s", flush=True)
    record["median"] = {k: statistics.median(v) for k, v in record["runs"].items()}
    record["real_time_factor_of_median"] = {k: v * env_step_s(FIDELITIES[k]) for k, v in record["median"].items()}
    write_json(args.out, record)
    print("medians:", {k: round(v, 1) for k, v in record["median"].items()})
    return 0


if __name__ == "__main__":
    sys.exit(main())
