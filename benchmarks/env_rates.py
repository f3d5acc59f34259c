"""Environment steps/s at the `default` and `fast` presets, the presets' table's protocol.

    python benchmarks/env_rates.py OUT.json [RUNS]

`rotor_gym.fidelity.env_steps_per_s` (RotorGroundEffect-v0, 400 uniformly random actions
drawn before the clock, the median of five blocks) at `default` then `fast`, RUNS times
alternated (default 5), with the numba threads of the process (all cores unless
NUMBA_NUM_THREADS says otherwise). Every run repeats the same trajectory, so the spread of
the runs is the machine's. The record carries the machine and the source revision.
"""

from __future__ import annotations

import json
import statistics
import sys


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if not argv or len(argv) > 2:
        print(__doc__.split("\n\n")[1].strip(), file=sys.stderr)
        return 2
    out, runs = argv[0], int(argv[1]) if len(argv) > 1 else 5
    from rotor_gym.bench import machine, source_revision
    from rotor_gym.fidelity import env_steps_per_s

    record = {"command": "python benchmarks/env_rates.py " + " ".join(argv), "machine": machine(),
              "source": source_revision(), "runs": {"default": [], "fast": []}}
    for _ in range(runs):
        for fidelity in ("default", "fast"):
            rate = env_steps_per_s(fidelity)
            record["runs"][fidelity].append(rate)
            print(f"{fidelity:8s} {rate:7.1f} steps/s", flush=True)
    record["median"] = {k: statistics.median(v) for k, v in record["runs"].items()}
    with open(out, "w") as f:
        json.dump(record, f, indent=1)
    print("medians:", {k: round(v, 1) for k, v in record["median"].items()})
    return 0


if __name__ == "__main__":
    sys.exit(main())
