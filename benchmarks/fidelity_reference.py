"""The solver-defaults reference of `rotor-gym fidelity`, written once and reused with
`--reference-json` (it takes about 15 minutes on the 2-core machine; the presets' runs
take a minute or two).

    python benchmarks/fidelity_reference.py benchmarks/results/fidelity_reference.json [NAME=VALUE ...]

NAME=VALUE (SolverSettings fields, as in benchmarks/sensitivity.py) measures the defaults
with those settings changed, and with --presets also every preset with the same change,
against that reference (for a change of the defaults the presets would follow).

Protocol (rotor_gym/fidelity.py): Caradonna-Tung, 8 deg fixed collective, 20 revolutions
per run, mean of revolutions 11-20; out of ground effect, at z/R 1.5, 1.0, 0.75, 0.6,
at 9 deg, and descending at 1 m/s. Provenance (commit, dirty flag, machine, wall time) is
recorded beside the figures.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

from rotor_gym import SolverSettings
from rotor_gym.bench import machine, source_revision
from rotor_gym.fidelity import FIDELITIES, measure, measure_against
from rotor_gym.io.files import write_json
from sensitivity import _change  # benchmarks/sensitivity.py, beside this script


def main(argv) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("out")
    p.add_argument("changes", nargs="*", help="NAME=VALUE[,NAME=VALUE...] changes of the defaults")
    p.add_argument("--presets", action="store_true", help="also measure every preset with the same changes")
    args = p.parse_args(argv)
    change = {}
    for text in args.changes:
        change.update(_change(text))
    t0 = time.perf_counter()
    reference = measure(SolverSettings(**change), revolutions=20.0, average_revs=10.0)
    record = {"reference": reference, "change": change, **source_revision(), "machine": machine(),
              "wall_s": time.perf_counter() - t0,
              "command": "python benchmarks/fidelity_reference.py " + " ".join(argv)}
    write_json(args.out, record)
    if args.presets:
        record["presets"] = {}
        for name, settings in FIDELITIES.items():
            record["presets"][name] = measure_against(settings.with_(**change), reference)
            record["wall_s"] = time.perf_counter() - t0
            write_json(args.out, record)
    print(json.dumps(record, indent=1))


if __name__ == "__main__":
    main(sys.argv[1:])
