"""The `rotor-gym` command: rotor presets, hover runs, benchmarks."""

from __future__ import annotations

import argparse
import json
import math
import sys

from . import __version__


def _settings_from_args(args):
    from .solver.settings import SolverSettings

    kw = {"dpsi_deg": args.dpsi, "n_spanwise": args.n_spanwise, "n_chordwise": args.n_chordwise,
          "profile_drag_cd0": args.cd0}
    return SolverSettings(**kw)


def cmd_rotors(args):
    from .geometry.presets import PRESETS

    if args.json:
        print(json.dumps({name: r.summary() for name, r in PRESETS.items()}, indent=2))
        return 0
    for name, rotor in PRESETS.items():
        s = rotor.summary()
        print(f"{name}")
        for key in ("radius_m", "chord_m", "n_blades", "root_cutout_r_over_R", "twist_deg", "airfoil",
                    "precone_deg", "rpm", "solidity", "tip_speed_m_s"):
            print(f"  {key:22s} {s[key]}")
        print(f"  {'description':22s} {s['description']}")
    return 0


def cmd_hover(args):
    from .geometry.presets import get_rotor
    from .io.vtk import write_vtk
    from .solver.uvlm import Simulation

    rotor = get_rotor(args.rotor)
    sim = Simulation(rotor, args.collective, _settings_from_args(args), climb_velocity_m_s=args.climb_velocity)
    result = sim.run(args.revolutions, ramp_revolutions=min(args.ramp_revolutions, args.revolutions),
                     progress=not args.no_progress)
    if args.vtk:
        paths = write_vtk(sim, args.vtk)
        print("wrote " + ", ".join(str(p) for p in paths), file=sys.stderr)
    if args.json:
        print(json.dumps(result.to_dict()))
        return 0
    print(f"rotor            {result.rotor}")
    print(f"collective       {result.collective_deg:g} deg, {result.revolutions:g} revolutions, dpsi {result.dpsi_deg:g} deg")
    print(f"C_T              {result.CT:.6f}   (variation over the last revolution {100 * result.CT_last_rev_variation:.2f} %)")
    print(f"C_Q = C_P        {result.CQ:.7f}")
    print(f"figure of merit  {result.FM:.4f}")
    print(f"thrust, torque   {result.thrust_n:.2f} N, {result.torque_nm:.3f} N m, power {result.power_w / 1000:.3f} kW")
    print(f"particles        {result.n_particles} (pruned {result.n_pruned})")
    print(f"wall time        {result.wall_time_s:.1f} s")
    return 0


def cmd_bench(args):
    from .bench import run_benchmarks

    report = run_benchmarks(quick=args.quick, revolutions=args.revolutions)
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        for section, values in report.items():
            print(section)
            if isinstance(values, dict):
                for k, v in values.items():
                    print(f"  {k:40s} {v}")
            else:
                print(f"  {values}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="rotor-gym", description="Free-wake vortex-lattice rotor solver (rotor_gym)")
    p.add_argument("--version", action="version", version=f"rotor_gym {__version__}")
    sub = p.add_subparsers(dest="command", required=True)

    r = sub.add_parser("rotors", help="list the rotor presets and their parameters")
    r.add_argument("--json", action="store_true", help="print one JSON object")
    r.set_defaults(func=cmd_rotors)

    h = sub.add_parser("hover", help="run a rotor in hover (or axial climb) and report its loads")
    h.add_argument("--rotor", default="caradonna-tung", help="preset name (see `rotor-gym rotors`)")
    h.add_argument("--collective", type=float, default=8.0, help="collective pitch at r/R = 0.75, deg, in [-30, 30]")
    h.add_argument("--revolutions", type=float, default=10.0, help="rotor revolutions to run")
    h.add_argument("--dpsi", type=float, default=10.0, help="azimuth step, deg")
    h.add_argument("--n-spanwise", type=int, default=12, help="spanwise rings per blade")
    h.add_argument("--n-chordwise", type=int, default=4, help="chordwise rings per blade")
    h.add_argument("--climb-velocity", type=float, default=0.0, help="axial climb velocity, m/s")
    h.add_argument("--cd0", type=float, default=0.0, help="uniform profile-drag coefficient (0: inviscid)")
    h.add_argument("--ramp-revolutions", type=float, default=1.0, help="start-up collective ramp, revolutions")
    h.add_argument("--json", action="store_true", help="print exactly one JSON object on stdout")
    h.add_argument("--vtk", metavar="DIR", help="write blades.vtu and particles.vtu into DIR")
    h.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    h.set_defaults(func=cmd_hover)

    b = sub.add_parser("bench", help="kernel throughput, hover steps/s, compile time, memory")
    b.add_argument("--json", action="store_true")
    b.add_argument("--quick", action="store_true", help="small sizes (a smoke run, not for reporting)")
    b.add_argument("--revolutions", type=float, default=10.0, help="length of the timed hover run")
    b.set_defaults(func=cmd_bench)
    return p


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except ValueError as exc:
        print(f"rotor-gym: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
