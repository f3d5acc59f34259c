"""The tip vortex of the free wake against Landgrebe's generalized hover wake.

    python benchmarks/tip_vortex.py OUT.json [--collective 8] [--revolutions 20] [--average 10] \
        [--change NAME=VALUE[,NAME=VALUE...]]

Runs the Caradonna-Tung rotor at the solver defaults (or with --change, SolverSettings fields
as in benchmarks/sensitivity.py) and takes the tip-vortex path
(`rotor_gym.solver.result.tip_vortex_path`: buffer tip nodes, then the particles shed at
the tip) and the rolled-up tip vortex's (`tip_vortex_centroid_path`: the centroid of the
vorticity trailed outboard of the bound circulation's peak) after every step of the last
revolution; each path's radius and depth below the rotor are averaged in bins of wake age
(the path repeats every 360/N_b deg of rotation, so these snapshots sample it at every
phase). Beside them, Landgrebe's tip-vortex path
(thesis eqs. 2.35-2.45, `rotor_gym.solver.prescribed.LandgrebeWake`; a correlation of
flow-visualisation measurements on model rotors) at the run's own C_T, the mean of its
last --average revolutions. The record carries the command, the machine and the source
revision.
"""

from __future__ import annotations

import argparse
import math
import sys
import time

import numpy as np

from rotor_gym.bench import machine, source_revision
from rotor_gym.geometry.presets import get_rotor
from rotor_gym.io.files import write_json
from rotor_gym.solver.prescribed import LandgrebeWake
from rotor_gym.solver.result import tip_vortex_centroid_path, tip_vortex_path
from rotor_gym.solver.settings import SolverSettings
from rotor_gym.solver.uvlm import Simulation
from rotor_gym.studies import path_at, revolution_means
from sensitivity import _change  # benchmarks/sensitivity.py, beside this script

AGES_DEG = (30, 90, 180, 270, 360, 540, 720)


def _binned(paths, bin_deg: float):
    """The snapshots' points averaged in wake-age bins of bin_deg centred on multiples of it."""
    age = np.concatenate([q["wake_age_deg"] for q in paths])
    r = np.concatenate([q["r_over_R"] for q in paths])
    z = np.concatenate([q["z_over_R"] for q in paths])
    edges = np.arange(-0.5 * bin_deg, age.max() + bin_deg, bin_deg)
    which = np.digitize(age, edges) - 1
    bins = []
    for b in range(len(edges) - 1):
        sel = which == b
        if np.any(sel):
            bins.append({"age_deg": float(np.mean(age[sel])), "r_over_R": float(np.mean(r[sel])),
                         "z_over_R": float(np.mean(z[sel])), "n": int(sel.sum())})
    return bins


def _interpolated(paths, step_deg: float):
    """Each snapshot's path interpolated linearly in wake age at multiples of step_deg (up to
    the youngest snapshot's oldest point), then averaged over the snapshots: for a path of one
    point per shed row, whose ages fall between the bins' centres."""
    top = min(max(q["wake_age_deg"]) for q in paths)
    grid = np.arange(0.0, top + 1e-9, step_deg)
    r = np.mean([path_at(q, grid, "r_over_R") for q in paths], axis=0)
    z = np.mean([path_at(q, grid, "z_over_R") for q in paths], axis=0)
    return [{"age_deg": float(a), "r_over_R": float(ri), "z_over_R": float(zi), "n": len(paths)}
            for a, ri, zi in zip(grid, r, z)]


def _at_ages(bins, bin_deg: float, wake: LandgrebeWake):
    """The bins nearest AGES_DEG, beside Landgrebe's path."""
    table = []
    for a in AGES_DEG:
        near = [b for b in bins if abs(b["age_deg"] - a) <= 0.5 * bin_deg]
        if not near:
            continue
        b = near[0]
        r_l, z_l = wake.tip(np.array([math.radians(b["age_deg"])]))
        table.append({"age_deg": b["age_deg"], "r_over_R": b["r_over_R"], "z_over_R": b["z_over_R"],
                      "landgrebe_r_over_R": float(r_l[0]), "landgrebe_z_over_R": float(-z_l[0])})
    return table


def main(argv) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("out")
    p.add_argument("--collective", type=float, default=8.0)
    p.add_argument("--revolutions", type=float, default=20.0)
    p.add_argument("--average", type=float, default=10.0, help="revolutions of the C_T mean")
    p.add_argument("--bin-deg", type=float, default=10.0, help="width of the wake-age bins")
    p.add_argument("--change", default="defaults", help="NAME=VALUE[,NAME=VALUE...] SolverSettings changes")
    args = p.parse_args(argv)
    change = _change(args.change)
    rotor = get_rotor("caradonna-tung")
    sim = Simulation(rotor, args.collective, SolverSettings(**change))
    n_rev = sim.steps_per_revolution
    t0 = time.perf_counter()
    res = sim.run(args.revolutions - 1.0, average_revolutions=min(args.average, args.revolutions - 1.0))
    ct = list(res.CT_history)
    paths, centroids = [], []
    for _ in range(n_rev):  # the last revolution, one snapshot a step
        ct.append(sim.step().CT)
        paths.append(tip_vortex_path(sim))
        centroids.append(tip_vortex_centroid_path(sim))
    wall = time.perf_counter() - t0
    k = int(round(args.average * n_rev))
    CT = float(np.mean(ct[-k:]))
    wake = LandgrebeWake(CT, rotor.solidity, float(rotor.twist_deg), sim.nb)
    bins = _binned(paths, args.bin_deg)
    table = _at_ages(bins, args.bin_deg, wake)
    centroid_bins = _interpolated(centroids, args.bin_deg)
    centroid_table = _at_ages(centroid_bins, args.bin_deg, wake)
    record = {"command": "python benchmarks/tip_vortex.py " + " ".join(argv), "machine": machine(),
              **source_revision(), "change": change, "collective_deg": args.collective, "revolutions": args.revolutions,
              "average_revolutions": args.average, "CT": CT, "CT_revolutions": revolution_means(ct, n_rev),
              "landgrebe": wake.as_dict(), "wall_time_s": wall,
              "n_particles": sim.n_particles, "at_ages": table, "binned_path": bins,
              "centroid_at_ages": centroid_table, "binned_centroid": centroid_bins}
    write_json(args.out, record)
    print(f"C_T {CT:.6f} (mean of the last {args.average:g} revolutions), {wall:.0f} s")
    print(f"{'age deg':>8} {'r/R':>7} {'centroid':>8} {'Landgrebe':>9} {'z/R':>7} {'centroid':>8} {'Landgrebe':>9}")
    for row, cen in zip(table, centroid_table):
        print(f"{row['age_deg']:8.0f} {row['r_over_R']:7.3f} {cen['r_over_R']:8.3f} {row['landgrebe_r_over_R']:9.3f} "
              f"{row['z_over_R']:7.3f} {cen['z_over_R']:8.3f} {row['landgrebe_z_over_R']:9.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
