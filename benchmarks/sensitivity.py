"""Sensitivity of the converged hover C_T to one solver setting at a time (issue: the thesis's
wake models and a wake that converges, item 2).

    python benchmarks/sensitivity.py relaxation=0.15 relaxation=0.6 particle_overlap=2.0 \\
        buffer_wake_age_deg=40 max_wake_age_revs=12 [--collective 8] [--revolutions 20] [--height Z_OVER_R]

Each NAME=VALUE is one run of the Caradonna-Tung rotor at the solver defaults with that one
setting changed (NAME=VALUE,NAME=VALUE changes several together; the defaults themselves
with `defaults`); the converged figure is the mean
of revolutions 11-20 with the scatter of the revolution means, and the wake's azimuthal
circulation about the shaft at the end of every revolution (rotor_gym.studies.wake_circulation), in
all, by radial band, and by revolution of wake age with where that part of the wake lies
(wake_circulation_by_age: where a drifting wake's circulation appears). Writes
benchmarks/results/sensitivity_<collective>deg[_z<height>].json after every run (command, commit,
machine, each run's settings, revolution means, wall time), so an interrupted study keeps
what it computed.
"""

from __future__ import annotations

import argparse
import ast
import sys
from pathlib import Path

import numpy as np

from rotor_gym.bench import machine, source_revision
from rotor_gym.errors import SolverDivergenceError
from rotor_gym.geometry.presets import get_rotor
from rotor_gym.io.files import write_json
from rotor_gym.solver.settings import SolverSettings
from rotor_gym.solver.uvlm import Simulation
from rotor_gym.studies import revolution_means, wake_circulation, wake_circulation_by_age


def _change(text: str) -> dict:
    """{} for 'defaults', else the settings of NAME=VALUE[,NAME=VALUE...]."""
    if text == "defaults":
        return {}
    change = {}
    for item in text.split(","):
        name, sep, value = item.partition("=")
        if not sep or name not in SolverSettings.__dataclass_fields__:
            raise SystemExit(f"sensitivity: {item!r} is not NAME=VALUE with NAME a SolverSettings field")
        try:
            change[name] = ast.literal_eval(value)
        except (ValueError, SyntaxError):
            change[name] = value
    SolverSettings(**change)  # refuses a bad value, naming the field
    return change


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("changes", nargs="+", help="NAME=VALUE[,NAME=VALUE...] (SolverSettings fields) or 'defaults'")
    p.add_argument("--collective", type=float, default=8.0)
    p.add_argument("--revolutions", type=float, default=20.0)
    p.add_argument("--height", type=float, default=None, help="hub height over R above a ground (default: none)")
    p.add_argument("--out", type=Path, default=None)
    args = p.parse_args(argv)
    changes = [_change(c) for c in args.changes]
    where = "" if args.height is None else f"_z{args.height:g}"
    out = args.out or Path(__file__).resolve().parent / "results" / f"sensitivity_{args.collective:g}deg{where}.json"
    record = {"command": "python benchmarks/sensitivity.py " + " ".join(argv if argv is not None else sys.argv[1:]),
              "machine": machine(), **source_revision(), "collective_deg": args.collective,
              "revolutions": args.revolutions, "height_over_R": args.height, "runs": []}
    for change in changes:
        sim = Simulation(get_rotor("caradonna-tung"), args.collective, SolverSettings(**change),
                         height_over_R=args.height)
        n = sim.steps_per_revolution
        circulation, by_age = [], []  # the wake's azimuthal circulation at the end of every revolution

        def each_step(sim, loads, n=n, circulation=circulation, by_age=by_age):
            if sim.state.step_index % n == 0:
                p = sim.particles()
                circulation.append(wake_circulation(p["pos"], p["alpha"], sim.R))
                rows = wake_circulation_by_age(p["pos"], p["alpha"], (sim.state.step_index - p["birth"]) / n, sim.R,
                                               hub_z_m=float(sim.hub[2]))
                by_age.append([{k: v for k, v in r.items() if k != "bands_over_R"} for r in rows])

        try:
            res = sim.run(args.revolutions, callback=each_step)
            ct, run = np.asarray(res.CT_history), {"n_particles": res.n_particles, "wall_time_s": res.wall_time_s,
                                                   "max_particle_speed_over_tip": res.max_particle_speed_over_tip,
                                                   "n_ground_removed": res.n_ground_removed, "n_pruned": res.n_pruned}
        except SolverDivergenceError as exc:  # recorded with its history, and the study goes on
            history = getattr(exc, "history", {})
            ct = np.asarray(history.get("CT_history", []))
            run = {"diverged": str(exc), "failed_step": history.get("failed_step"),
                   "wall_time_s": history.get("wall_time_s")}
        revs = np.asarray(revolution_means(ct, n))
        complete = "diverged" not in run and revs.size >= 20
        late = revs[10:20]
        record["runs"].append({
            "change": change, "revolution_means": [float(v) for v in revs],
            "CT_mean_11_20": float(late.mean()) if complete else None,
            "scatter_11_20": float(late.std() / late.mean()) if complete else None,
            "drift_16_20_vs_11_15": float(revs[15:20].mean() / revs[10:15].mean() - 1.0) if complete else None,
            "wake_circulation_total": [c["total"] for c in circulation],
            "wake_circulation_by_band": [c["by_band"] for c in circulation],
            "wake_circulation_bands_over_R": circulation[0]["bands_over_R"] if circulation else None,
            "wake_circulation_by_age": by_age,
            **run})
        write_json(out, record)
        last = record["runs"][-1]
        print(f"{change or 'defaults'}: C_T 11-20 {last['CT_mean_11_20']}, {last.get('diverged', '')} "
              f"{last['wall_time_s']:.0f} s", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
