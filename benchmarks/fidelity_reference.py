"""The solver-defaults reference of `rotor-gym fidelity`, written once and reused with
`--reference-json` (it takes about 15 minutes on the 2-core machine; the presets' runs
take a minute or two).

    python benchmarks/fidelity_reference.py benchmarks/results/fidelity_reference.json

Protocol (rotor_gym/fidelity.py): Caradonna-Tung, 8 deg fixed collective, 20 revolutions
per run, mean of revolutions 11-20; out of ground effect, at z/R 1.5, 1.0, 0.75, 0.6,
at 9 deg, and descending at 1 m/s. Provenance (commit, dirty flag, machine, wall time) is
recorded beside the figures.
"""

from __future__ import annotations

import json
import sys
import time

from rotor_gym import SolverSettings
from rotor_gym.bench import machine, source_revision
from rotor_gym.fidelity import measure
from rotor_gym.io.files import write_json


def main(path: str) -> None:
    t0 = time.perf_counter()
    reference = measure(SolverSettings(), revolutions=20.0, average_revs=10.0)
    record = {"reference": reference, **source_revision(),
              "machine": machine(),
              "wall_s": time.perf_counter() - t0, "command": f"python benchmarks/fidelity_reference.py {path}"}
    write_json(path, record)
    print(json.dumps(reference, indent=1))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: python benchmarks/fidelity_reference.py OUT.json")
    main(sys.argv[1])
