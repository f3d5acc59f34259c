"""The blade lattice's convergence in its strips under one fixed prescribed wake.

    python benchmarks/lattice_convergence.py OUT.json [--collective 8] [--ct-geometry 0.005] \
        [--strips 6,12,18,24,36,48,72,96] [--wake-revolutions 10]

Caradonna-Tung, the solver's blade lattice (SolverSettings defaults but the strips) under
Landgrebe's prescribed hover wake built once for the thrust coefficient --ct-geometry (no
thrust iteration: one solve per lattice), with two sheets (`prescribed_wake_hover(sheet=)`):
"tip", every trailer on the tip vortex's descent and contraction (a rigid wake, the same
shape at every strip count, so that only the lattice and the wake's quadrature are refined),
and "landgrebe", the inboard sheet, whose tip vortex is the outermost trailer alone (its
circulation, that of the last strip, falls as the strips narrow). The record carries the
command, the machine and the source revision.
"""

from __future__ import annotations

import argparse
import sys
import time

from rotor_gym.bench import machine, source_revision
from rotor_gym.geometry.presets import get_rotor
from rotor_gym.io.files import write_json
from rotor_gym.solver.prescribed import SHEETS, prescribed_wake_hover
from rotor_gym.solver.settings import SolverSettings


def main(argv) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("out")
    p.add_argument("--collective", type=float, default=8.0)
    p.add_argument("--ct-geometry", type=float, default=0.005, help="C_T of the wake's geometry")
    p.add_argument("--strips", default="6,12,18,24,36,48,72,96")
    p.add_argument("--wake-revolutions", type=float, default=10.0)
    args = p.parse_args(argv)
    strips = [int(s) for s in args.strips.split(",")]
    rotor = get_rotor("caradonna-tung")
    rows = []
    t0 = time.perf_counter()
    for sheet in SHEETS:
        for n in strips:
            r = prescribed_wake_hover(rotor, args.collective, SolverSettings(n_spanwise=n),
                                      wake_revolutions=args.wake_revolutions, max_iterations=1,
                                      ct_start=args.ct_geometry, sheet=sheet)
            rows.append({"sheet": sheet, "n_spanwise": n, "CT": r.CT})
            print(f"{sheet:>9} {n:4d} strips  C_T {r.CT:.6f}", flush=True)
    record = {"command": "python benchmarks/lattice_convergence.py " + " ".join(argv), "machine": machine(),
              **source_revision(), "collective_deg": args.collective, "ct_geometry": args.ct_geometry,
              "wake_revolutions": args.wake_revolutions, "settings": "SolverSettings() but n_spanwise",
              "wall_time_s": time.perf_counter() - t0, "runs": rows}
    write_json(args.out, record)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
