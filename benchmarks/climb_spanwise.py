"""Where along the blade the free wake and blade-element momentum theory lose thrust to climb.

    python benchmarks/climb_spanwise.py OUT.json [--collective 12] [--climb-ratio 0.06] \
        [--revolutions 20] [--average 10]

Runs the Caradonna-Tung rotor at the solver defaults in hover and in axial climb at
V_c/(Omega R) = --climb-ratio, each for --revolutions with C_T the mean of the last --average,
and takes each run's spanwise loading at its last step, dC_T/d(r/R) = sigma c_l (r/R)^2 / 2
(the blade-element form of rotor_gym.theory.bemt's dCT_dr), beside BEMT's (with Prandtl's tip
loss) at the same collective and climb speed. It records, per strip, what each loses to
climb, and the rolled-up tip vortex's depth below the rotor at wake ages 90 and 180 deg
(result.tip_vortex_centroid: where the next blade meets its predecessor's tip vortex). The
record carries the command, the machine and the source revision.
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
from rotor_gym.studies import path_at
from rotor_gym.theory.bemt import bemt

AGES_DEG = (90.0, 180.0)


def _run(rotor, collective, climb_velocity, revolutions, average):
    sim = Simulation(rotor, collective, SolverSettings(), climb_velocity_m_s=climb_velocity)
    res = sim.run(revolutions, average_revolutions=average)
    r = np.asarray(res.spanwise["r_over_R"])
    dct = 0.5 * rotor.solidity * np.asarray(res.spanwise["cl"]) * r**2
    depth = path_at(res.tip_vortex_centroid, np.asarray(AGES_DEG))
    return res, r, dct, depth


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("out")
    p.add_argument("--collective", type=float, default=12.0)
    p.add_argument("--climb-ratio", type=float, default=0.06)
    p.add_argument("--revolutions", type=float, default=20.0)
    p.add_argument("--average", type=float, default=10.0)
    args = p.parse_args(argv)
    rotor = get_rotor("caradonna-tung")
    v_c = args.climb_ratio * rotor.tip_speed_m_s
    hover, r, d_hover, z_hover = _run(rotor, args.collective, 0.0, args.revolutions, args.average)
    climb, _, d_climb, z_climb = _run(rotor, args.collective, v_c, args.revolutions, args.average)
    b_hover = bemt(rotor, args.collective)
    b_climb = bemt(rotor, args.collective, climb_velocity_m_s=v_c)
    bd_hover = np.interp(r, b_hover.r, b_hover.dCT_dr)
    bd_climb = np.interp(r, b_climb.r, b_climb.dCT_dr)
    lost, b_lost = d_hover - d_climb, bd_hover - bd_climb
    record = {"command": "python benchmarks/climb_spanwise.py " + " ".join(argv), "machine": machine(),
              **source_revision(), "collective_deg": args.collective, "climb_ratio": args.climb_ratio,
              "revolutions": args.revolutions, "average_revolutions": args.average,
              "CT": {"hover": hover.CT, "climb": climb.CT, "bemt_hover": b_hover.CT, "bemt_climb": b_climb.CT},
              "wall_time_s": hover.wall_time_s + climb.wall_time_s,
              "tip_vortex_depth_over_R": {"ages_deg": list(AGES_DEG), "hover": [float(v) for v in z_hover],
                                          "climb": [float(v) for v in z_climb]},
              "strips": [{"r_over_R": float(r[i]), "dCT_dr_hover": float(d_hover[i]), "dCT_dr_climb": float(d_climb[i]),
                          "bemt_dCT_dr_hover": float(bd_hover[i]), "bemt_dCT_dr_climb": float(bd_climb[i]),
                          "lost_over_bemt_lost": float(lost[i] / b_lost[i]) if b_lost[i] != 0.0 else None}
                         for i in range(r.size)]}
    write_json(args.out, record)
    print(f"C_T lost to climb: vorton {hover.CT - climb.CT:.6f}, BEMT {b_hover.CT - b_climb.CT:.6f}; "
          f"tip vortex at {AGES_DEG[1]:g} deg {z_hover[1]:.3f} R (hover), {z_climb[1]:.3f} R (climb)")
    for s in record["strips"]:
        print(f"r/R {s['r_over_R']:.3f}: lost {s['dCT_dr_hover'] - s['dCT_dr_climb']:.5f} against BEMT's "
              f"{s['bemt_dCT_dr_hover'] - s['bemt_dCT_dr_climb']:.5f} ({s['lost_over_bemt_lost']:.2f})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
