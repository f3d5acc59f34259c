"""Whether the wake's particles still overlap, revolution of wake age by revolution.

    python benchmarks/wake_overlap.py OUT.json [--collective 5] [--revolutions 20] \
        [--change NAME=VALUE[,NAME=VALUE...]]

A vortex-particle field represents a smooth vorticity only while neighbouring cores overlap:
the distance h from a particle to its nearest neighbour below its core sigma (Winckelmans &
Leonard; a particle method remeshes when h/sigma grows past about 1). Stretching moves
particles apart along a stretched vortex tube and raises their strengths; once h/sigma passes
1 the particles are separate blobs and the discrete field no longer keeps the circulation of
the tube they stand for. This script runs the Caradonna-Tung rotor (--change: SolverSettings
fields as in benchmarks/sensitivity.py) and, at the end, for every revolution of wake age,
records the particles' h/sigma (median, 90th percentile; sigma the core the flow sees, grown
with age when core_growth is on) and the wake's circulation about the shaft
(studies.wake_circulation_by_age). The record carries the command, the machine and the source
revision.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from rotor_gym.bench import machine, source_revision
from rotor_gym.geometry.presets import get_rotor
from rotor_gym.io.files import write_json
from rotor_gym.solver.settings import SolverSettings
from rotor_gym.solver.uvlm import Simulation
from rotor_gym.studies import revolution_means, wake_circulation_by_age
from sensitivity import _change  # benchmarks/sensitivity.py, beside this script


def nearest_neighbour_distance(pos: np.ndarray, chunk: int = 512) -> np.ndarray:
    """(N,) distance from each point of pos (3, N) to its nearest other point, by direct
    search in chunks of targets."""
    pts = np.ascontiguousarray(pos.T)
    out = np.empty(pts.shape[0])
    sq = np.einsum("ij,ij->i", pts, pts)
    for i0 in range(0, pts.shape[0], chunk):
        t = pts[i0:i0 + chunk]
        d2 = sq[i0:i0 + chunk, None] + sq[None, :] - 2.0 * t @ pts.T
        d2[np.arange(t.shape[0]), np.arange(i0, i0 + t.shape[0])] = np.inf
        out[i0:i0 + chunk] = np.sqrt(np.maximum(d2.min(axis=1), 0.0))
    return out


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("out")
    p.add_argument("--collective", type=float, default=5.0)
    p.add_argument("--revolutions", type=float, default=20.0)
    p.add_argument("--change", default="defaults")
    args = p.parse_args(argv)
    change = _change(args.change)
    sim = Simulation(get_rotor("caradonna-tung"), args.collective, SolverSettings(**change))
    result = sim.run(args.revolutions)
    n_rev = sim.steps_per_revolution
    parts = sim.particles()
    pos = parts["pos"]
    age = (sim.state.step_index - parts["birth"]) / n_rev
    ratio = nearest_neighbour_distance(pos) / sim.particle_cores()
    circulation = wake_circulation_by_age(pos, parts["alpha"], age, sim.R, hub_z_m=float(sim.hub[2]))
    rows = []
    for row in circulation:
        lo, hi = row["age_revs"]
        sel = (age >= lo) & (age < hi)
        rows.append({**{k: v for k, v in row.items() if k != "bands_over_R"},
                     "h_over_sigma_median": float(np.median(ratio[sel])) if sel.any() else None,
                     "h_over_sigma_p90": float(np.percentile(ratio[sel], 90)) if sel.any() else None})
    record = {"command": "python benchmarks/wake_overlap.py " + " ".join(argv), "machine": machine(),
              **source_revision(), "change": change, "collective_deg": args.collective,
              "revolutions": args.revolutions, "CT_revolutions": revolution_means(result.CT_history, n_rev),
              "wall_time_s": result.wall_time_s, "n_particles": int(pos.shape[1]),
              "bands_over_R": circulation[0]["bands_over_R"] if circulation else None, "by_age": rows}
    write_json(args.out, record)
    for r in rows:
        print(f"age {r['age_revs'][0]:.0f}-{r['age_revs'][1]:.0f} rev: {r['n_particles']:6d} particles, h/sigma "
              f"median {r['h_over_sigma_median']:.2f}, 90 % {r['h_over_sigma_p90']:.2f}, circulation {r['total']:+.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
