"""Candidate fidelity presets against a solver-defaults reference (the figures of
`rotor-gym fidelity`), to choose the presets from measurements.

    python benchmarks/preset_candidates.py REFERENCE.json OUT.json [--base default] \
        [--revolutions 20 --average 10] CHANGE [CHANGE ...]

REFERENCE.json is a benchmarks/fidelity_reference.py record; each CHANGE is 'as-is' (the
base preset) or NAME=VALUE[,NAME=VALUE...] (SolverSettings fields, as in
benchmarks/sensitivity.py) applied to the base preset. Every candidate runs the protocol of
rotor_gym/fidelity.measure (8 deg out of ground effect, at z/R 1.5, 1.0, 0.75, 0.6, at 9 deg and
descending at 1 m/s), by default over the presets' protocol (rotor_gym.fidelity.measured_revolutions:
70 revolutions, the mean of the last 60, for an 8-revolution wake); --revolutions 20 --average 10
gives the reference's shorter protocol, and shows how much of a preset's error is the scatter
of its revolution means. --env-rate also measures RotorGroundEffect-v0's steps/s with each
candidate in place of the base preset (rotor_gym.fidelity.env_steps_per_s; the environment's
step is one solver step, so a candidate with another dpsi_deg has another step in flight time,
and the record gives the real-time factor too). The record is rewritten after every candidate,
with its provenance.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

from rotor_gym.bench import machine, source_revision
from rotor_gym.fidelity import FIDELITIES, measure_against
from rotor_gym.io.files import write_json
from sensitivity import _change  # benchmarks/sensitivity.py, beside this script


def env_rate(settings, base: str) -> dict:
    """Environment steps/s with `settings` installed as the preset `base` for the measurement
    (restored after it; the environment's cached hover wakes are dropped before and after),
    and the real-time factor: flight seconds per wall second."""
    from rotor_gym import fidelity
    from rotor_gym.envs.landing import _HOVER_CACHE

    saved = fidelity.FIDELITIES[base]
    fidelity.FIDELITIES[base] = settings
    _HOVER_CACHE.clear()
    try:
        rate = fidelity.env_steps_per_s(base)
    finally:
        fidelity.FIDELITIES[base] = saved
        _HOVER_CACHE.clear()
    step_s = fidelity.env_step_s(settings)
    return {"env_steps_per_s": rate, "env_step_s": step_s, "real_time_factor": rate * step_s}


def main(argv) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("reference", help="a benchmarks/fidelity_reference.py JSON")
    p.add_argument("out")
    p.add_argument("changes", nargs="+", help="'as-is' or NAME=VALUE[,NAME=VALUE...] changes of the base preset")
    p.add_argument("--base", default="default", choices=sorted(FIDELITIES))
    p.add_argument("--revolutions", type=float, default=None, help="run length (default: the presets' protocol)")
    p.add_argument("--average", type=float, default=None, help="revolutions averaged (default: the protocol's)")
    p.add_argument("--env-rate", action="store_true", help="also measure the environment's steps/s with each candidate")
    args = p.parse_args(argv)
    with open(args.reference) as fh:
        reference = json.load(fh)["reference"]
    changes = [{} if c == "as-is" else _change(c) for c in args.changes]
    t0 = time.perf_counter()
    record = {"reference_file": args.reference, "reference": reference, "base": args.base,
              "candidates": [], **source_revision(), "machine": machine(),
              "command": "python benchmarks/preset_candidates.py " + " ".join(argv)}
    for change in changes:
        m = measure_against(FIDELITIES[args.base].with_(**change), reference, revolutions=args.revolutions,
                            average_revs=args.average)
        if args.env_rate:
            m["speed"] = env_rate(FIDELITIES[args.base].with_(**change), args.base)
        record["candidates"].append({"change": change, **m})
        record["wall_s"] = time.perf_counter() - t0
        write_json(args.out, record)
        e = m["error"]
        print(f"{change or 'as-is'}: C_T {100 * e['CT_oge']:+.1f} %, increments "
              + " / ".join(f"{100 * v:+.0f}" for v in e["increment"].values())
              + f" %, slope {100 * e['collective_slope']:+.1f} %, {m['wall_time_s']:.0f} s"
              + (f", {m['speed']['env_steps_per_s']:.0f} env steps/s ({m['speed']['real_time_factor']:.2f} x real time)"
                 if args.env_rate else ""), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
