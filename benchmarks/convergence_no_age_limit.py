"""Convergence-study companion: the 8 deg Caradonna-Tung hover for 10 revolutions with no age
limit on the wake (max_wake_age_revs=None), to separate the spanwise sensitivity from the
wake's pruning (README, "Convergence").

    python benchmarks/convergence_no_age_limit.py --n-spanwise 24

Writes benchmarks/results/convergence_no_age_limit_ns{N}.json (C_T, its history, particles,
wall time).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from rotor_gym.geometry.presets import get_rotor
from rotor_gym.io.files import write_json
from rotor_gym.solver.settings import SolverSettings
from rotor_gym.solver.uvlm import Simulation


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--n-spanwise", type=int, default=12)
    p.add_argument("--revolutions", type=float, default=10.0)
    args = p.parse_args(argv)
    settings = SolverSettings(n_spanwise=args.n_spanwise, max_wake_age_revs=None)  # validates N
    sim = Simulation(get_rotor("caradonna-tung"), 8.0, settings)
    t0 = time.perf_counter()
    result = sim.run(args.revolutions, progress=True)
    record = {"n_spanwise": args.n_spanwise, "max_wake_age_revs": None, "revolutions": args.revolutions,
              "CT": result.CT, "CT_history": list(map(float, result.CT_history)),
              "n_particles": int(sim.n_particles), "wall_time_s": time.perf_counter() - t0}
    out = Path(__file__).resolve().parent / "results" / f"convergence_no_age_limit_ns{args.n_spanwise}.json"
    write_json(out, record)
    print(f"C_T = {result.CT:.6f}, {sim.n_particles} particles, {record['wall_time_s']:.0f} s -> {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
