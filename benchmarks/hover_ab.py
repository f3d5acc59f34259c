"""The main job's wall time at two commits, alternated on the same machine.

    python benchmarks/hover_ab.py BASE_REV OUT.json [--new-rev HEAD] [--rounds 2] \
        [--revolutions 10] [--collective 8]

Each revision's `rotor_gym/` is unpacked (`git archive`) into a directory of its own, and
`python -m rotor_gym hover --collective C --revolutions R --json` runs from it in a fresh
process, base and new in turns for the given rounds, after a 0.3-revolution run of each that
fills its numba cache (the timed runs load their kernels from it). On a shared machine whose
speed drifts over minutes, only such alternated runs compare; the record keeps every run's
wall time and C_T, the medians and the machine.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from _revisions import ROOT, unpack


def _hover(src: Path, revolutions: float, collective: float) -> dict:
    env = dict(os.environ, PYTHONPATH=str(src))
    cmd = [sys.executable, "-m", "rotor_gym", "hover", "--collective", str(collective), "--revolutions",
           str(revolutions), "--json", "--no-progress"]
    out = subprocess.run(cmd, cwd=src, env=env, check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("base_rev")
    ap.add_argument("out")
    ap.add_argument("--new-rev", default="HEAD")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--revolutions", type=float, default=10.0)
    ap.add_argument("--collective", type=float, default=8.0)
    args = ap.parse_args(argv)
    if args.rounds < 1:
        ap.error(f"--rounds must be at least 1, got {args.rounds}")
    sys.path.insert(0, str(ROOT))
    from rotor_gym.bench import machine
    from rotor_gym.io.files import write_json

    with tempfile.TemporaryDirectory() as tmp:
        dirs, commits = {}, {}
        for name, rev in (("base", args.base_rev), ("new", args.new_rev)):
            dirs[name] = Path(tmp) / name
            dirs[name].mkdir()
            commits[name] = unpack(rev, dirs[name])
        for name in dirs:
            _hover(dirs[name], 0.3, args.collective)  # compiles into this copy's cache
        runs = {name: [] for name in dirs}
        for r in range(args.rounds):
            order = ("base", "new") if r % 2 == 0 else ("new", "base")
            for name in order:
                res = _hover(dirs[name], args.revolutions, args.collective)
                runs[name].append({"round": r, "wall_time_s": res["wall_time_s"], "CT": res["CT"],
                                   "n_particles": res["n_particles"]})
                print(f"round {r} {name}: {res['wall_time_s']:.1f} s, C_T {res['CT']:.7f}", flush=True)
    report = {"machine": machine(), "command": " ".join(["python", "benchmarks/hover_ab.py", *sys.argv[1:]]),
              "case": f"rotor-gym hover --collective {args.collective} --revolutions {args.revolutions}",
              "commits": commits, "runs": runs,
              "median_wall_time_s": {k: statistics.median(x["wall_time_s"] for x in v) for k, v in runs.items()},
              "median_ratio_base_over_new": statistics.median(
                  b["wall_time_s"] / n["wall_time_s"] for b, n in zip(runs["base"], runs["new"]))}
    write_json(args.out, report)  # atomic: never a half-written record
    return report


if __name__ == "__main__":
    main()
