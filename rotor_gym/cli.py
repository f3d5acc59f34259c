"""The `rotor-gym` command: rotor presets, hover runs, benchmarks."""

from __future__ import annotations

import argparse
import json
import sys
import time

from . import __version__
from .fidelity import FIDELITIES as FIDELITY_NAMES
from .errors import SolverDivergenceError
from .kernels.particles import PRECISIONS, RELAXATION_SCHEMES
from .wake.convection import INTEGRATORS

EXIT_BAD_INPUT = 2  # a ValueError: the message names the field, its value and the allowed range
EXIT_DIVERGED = 3  # the solver diverged (SolverDivergenceError); --json still prints the history


def _settings_from_args(args):
    from .solver.settings import SolverSettings

    if getattr(args, "fidelity", None):
        from .fidelity import FIDELITIES

        settings = FIDELITIES[args.fidelity].with_(profile_drag_cd0=args.cd0)
        if getattr(args, "integrator", None):
            settings = settings.with_(integrator=args.integrator)
        return settings.with_(particle_precision=args.precision) if args.precision else settings
    kw = {"dpsi_deg": args.dpsi, "n_spanwise": args.n_spanwise, "n_chordwise": args.n_chordwise,
          "profile_drag_cd0": args.cd0, "particle_precision": args.precision or "float64",
          "integrator": getattr(args, "integrator", None) or "euler"}
    if getattr(args, "wake", None) == "panel":
        kw["wake_model"] = "panel"
    if getattr(args, "core", None):
        kw["ring_core_model"] = args.core
    if getattr(args, "core_size", None) is not None:
        kw["wake_core_over_chord"] = None if args.core_size == "bound" else args.core_size
    if getattr(args, "wake_age", None) is not None:
        kw["max_wake_age_revs"] = args.wake_age
    if getattr(args, "core_growth", None) is not None:
        kw["core_growth"] = args.core_growth == "on"
    if getattr(args, "relaxation_scheme", None):
        kw["relaxation_scheme"] = args.relaxation_scheme
    return SolverSettings(**kw)


def _core_size(text: str):
    """--core-size: 'bound' or a number (checked against its range by SolverSettings)."""
    if text == "bound":
        return text
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number or 'bound', got {text!r}") from None


def _core_sizes(text: str) -> list:
    """--core-sizes: a comma-separated list of what --core-size takes; 'bound' becomes None."""
    return [None if size == "bound" else size for size in (_core_size(v.strip()) for v in text.split(",") if v.strip())]


def _numbers(name: str, text: str) -> list[float]:
    """A comma-separated list of numbers from the command line, or a ValueError naming it."""
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise ValueError(f"{name} must be comma-separated numbers, got {text!r}") from None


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
    if args.wake == "prescribed":
        return _hover_prescribed(args, rotor)
    sim = Simulation(rotor, args.collective, _settings_from_args(args), climb_velocity_m_s=args.climb_velocity,
                     height_over_R=args.height)
    try:
        result = sim.run(args.revolutions, ramp_revolutions=min(args.ramp_revolutions, args.revolutions),
                         progress=not args.no_progress, thrust_coefficient=args.thrust_coefficient,
                         average_revolutions=args.average_revolutions)
    except SolverDivergenceError as exc:
        history = getattr(exc, "history", {})
        if args.json:
            print(json.dumps({"diverged": True, "error": str(exc), "rotor": args.rotor,
                              "collective_deg": args.collective, **history}, allow_nan=False))
        done = history.get("revolutions_completed")
        extra = f" after {done:.3g} revolutions" if done is not None else ""
        print(f"rotor-gym: error: {exc}{extra}", file=sys.stderr)
        return EXIT_DIVERGED
    if result.transient is not None:
        print(f"rotor-gym: warning: C_T, C_Q and FM are transient, not results: {result.transient}", file=sys.stderr)
    if args.vtk:
        paths = write_vtk(sim, args.vtk)
        print("wrote " + ", ".join(str(p) for p in paths), file=sys.stderr)
    if args.json:
        print(json.dumps({**result.to_dict(), **_provenance(args)}, allow_nan=False))
        return 0
    print(f"rotor            {result.rotor}")
    print(f"collective       {result.collective_deg:g} deg, {result.revolutions:g} revolutions, dpsi {result.dpsi_deg:g} deg")
    if result.average_revolutions != 1.0:
        print(f"loads            means over the last {result.average_revolutions:g} revolutions")
    if result.height_over_R is not None:
        print(f"height           z/R = {result.height_over_R:g} above the ground")
    if result.thrust_coefficient_target is not None:
        state = "converged" if result.trim_converged else "NOT converged"
        print(f"trim             C_T target {result.thrust_coefficient_target:g}: {state}, collective {result.collective_deg:.3f} deg")
    note = "   TRANSIENT (see the warning)" if result.transient is not None else ""
    print(f"C_T              {result.CT:.6f}   (variation over the last revolution "
          f"{100 * result.CT_last_rev_variation:.2f} %){note}")
    print(f"C_Q = C_P        {result.CQ:.7f}")
    print(f"figure of merit  {result.FM:.4f}")
    print(f"thrust, torque   {result.thrust_n:.2f} N, {result.torque_nm:.3f} N m, power {result.power_w / 1000:.3f} kW")
    print(f"particles        {result.n_particles} (pruned {result.n_pruned})")
    print(f"wall time        {result.wall_time_s:.1f} s")
    return 0


def _hover_prescribed(args, rotor):
    from .solver.prescribed import prescribed_wake_hover

    for name, value, default in (("--height", args.height, None), ("--climb-velocity", args.climb_velocity, 0.0),
                                 ("--thrust-coefficient", args.thrust_coefficient, None),
                                 ("--vtk", args.vtk, None)):
        if value != default:
            raise ValueError(f"{name}={value!r} is not available with --wake prescribed (Landgrebe's wake is for "
                             "hover out of ground effect); leave it out")
    result = prescribed_wake_hover(rotor, args.collective, _settings_from_args(args),
                                   wake_revolutions=args.wake_revolutions)
    if args.json:
        print(json.dumps(result.to_dict(), allow_nan=False))
        return 0
    state = "converged" if result.converged else "NOT converged"
    print(f"rotor            {result.rotor}")
    print(f"collective       {result.collective_deg:g} deg, prescribed wake (Landgrebe), "
          f"{result.wake_revolutions:g} revolutions long")
    print(f"iterations       {result.iterations} ({state}); C_T by iteration "
          + ", ".join(f"{c:.6f}" for c in result.CT_iterations))
    print(f"C_T              {result.CT:.6f}")
    print(f"C_Q = C_P        {result.CQ:.7f}")
    print(f"figure of merit  {result.FM:.4f}")
    return 0 if result.converged else EXIT_DIVERGED


def _plot_and_json(args, result: dict, plot) -> bool:
    """Write the --plot figure of a study's result and, with --json, print the result as
    one JSON object with the command, the machine and the source commit; True if printed."""
    if args.plot:
        plot(result, args.plot)
        print(f"wrote {args.plot}", file=sys.stderr)
    if not args.json:
        return False
    from .solver.result import _finite_or_none

    result.update(_provenance(args))
    print(json.dumps(_finite_or_none(result), allow_nan=False))
    return True


def _provenance(args) -> dict:
    """What a result of record carries: the command, the machine, the source commit (and
    whether the tree was dirty)."""
    from .bench import machine, source_revision

    return {"command": "rotor-gym " + " ".join(args.argv), "machine": machine(), **source_revision()}


def cmd_compare(args):
    from .compare import compare_models, plot_compare
    from .geometry.presets import get_rotor

    collectives = _numbers("collectives", args.collectives)
    models = [m.strip() for m in args.models.split(",") if m.strip()]
    heights = _numbers("heights", args.heights) if args.heights else None
    table = compare_models(get_rotor(args.rotor), collectives, models, heights=heights, revolutions=args.revolutions,
                           settings=_settings_from_args(args),
                           progress=None if args.no_progress else (lambda msg: print(msg, file=sys.stderr)))
    table["revolutions"] = args.revolutions
    if _plot_and_json(args, table, plot_compare):
        return 0
    names = list(table["models"])
    print(f"{table['rotor']}: C_T by model")
    print(f"{'collective':>10} " + " ".join(f"{n:>11}" for n in names))
    for i, c in enumerate(table["collectives"]):
        print(f"{c:10g} " + " ".join(f"{table['models'][n][i]:11.6f}" for n in names))
    for n in names:
        for c, note in zip(table["collectives"], table["notes"][n]):
            if note:
                print(f"  {n} at {c:g} deg: {note}")
    ge = table.get("ground_effect")
    if ge:
        print("T_IGE / T_OGE at fixed collective")
        print(f"{'':>22} " + " ".join(f"z/R={h:<7g}" for h in ge["heights"]))
        print(f"{'Cheeseman-Bennett':>22} " + " ".join(f"{r:11.4f}" for r in ge["cheeseman_bennett"]))
        for c, row in zip(table["collectives"], ge.get("vorton", [])):
            print(f"{f'vorton, {c:g} deg':>22} " + " ".join(f"{r:11.4f}" for r in row))
    return 0


def cmd_ground_effect(args):
    from .geometry.presets import get_rotor
    from .studies import ground_effect_sweep, plot_ground_effect

    heights = _numbers("heights", args.heights)
    sweep = ground_effect_sweep(get_rotor(args.rotor), heights, collective_deg=args.collective,
                                thrust_coefficient=args.thrust_coefficient, settings=_settings_from_args(args),
                                revolutions=args.revolutions, average_revolutions=args.average_revolutions,
                                jobs=args.jobs, progress=not args.no_progress)
    if _plot_and_json(args, sweep, plot_ground_effect):
        return 0
    ratio = "T_IGE_over_T_OGE" if sweep["mode"] == "fixed_collective" else "P_IGE_over_P_OGE"
    trimmed = sweep["mode"] == "fixed_thrust"

    def trim(row):
        return f" {'yes' if row['trim_converged'] else 'NO':>14}" if trimmed else ""

    print(f"{sweep['rotor']}, {sweep['mode']}, means of the last {sweep['average_revolutions']:g} of "
          f"{sweep['revolutions']:g} revolutions")
    print(f"{'z/R':>6} {'C_T':>10} {'C_P':>11} {'collective':>10} {ratio:>18}" + (f" {'trim converged':>14}" if trimmed else ""))
    print(f"{'OGE':>6} {sweep['oge']['CT']:10.6f} {sweep['oge']['CP']:11.7f} {sweep['oge']['collective_deg']:10.3f} "
          f"{'':>18}" + trim(sweep["oge"]))
    for row in sweep["heights"]:
        print(f"{row['height_over_R']:6.2f} {row['CT']:10.6f} {row['CP']:11.7f} {row['collective_deg']:10.3f} "
              f"{row[ratio]:18.4f}" + trim(row))
    return 0


def cmd_climb(args):
    from .geometry.presets import get_rotor
    from .studies import climb_sweep, plot_climb

    sweep = climb_sweep(get_rotor(args.rotor), _numbers("climb-ratios", args.climb_ratios),
                        collective_deg=args.collective, settings=_settings_from_args(args),
                        revolutions=args.revolutions, average_revolutions=args.average_revolutions,
                        progress=not args.no_progress)
    if _plot_and_json(args, sweep, plot_climb):
        return 0
    print(f"{sweep['rotor']}, axial climb at {sweep['collective_deg']:g} deg collective, means of the last "
          f"{sweep['average_revolutions']:g} of {sweep['revolutions']:g} revolutions")
    print(f"{'Vc/(OR)':>8} {'C_T':>10} {'C_P':>11} {'BEMT C_T':>10} {'BEMT C_P':>11} {'momentum C_T':>12} "
          f"{'lost/BEMT':>9}")
    for r in sweep["climb"]:
        lost = "" if r["CT_lost_over_bemt"] is None else f"{r['CT_lost_over_bemt']:9.3f}"
        flag = "  (transient)" if r["transient"] else ""
        print(f"{r['climb_ratio']:8.3f} {r['CT']:10.6f} {r['CP']:11.7f} {r['bemt_CT']:10.6f} {r['bemt_CP']:11.7f} "
              f"{r['momentum_CT']:12.6f} {lost:>9}{flag}")
    return 0


def cmd_study(args):
    from .geometry.presets import get_rotor
    from .studies import core_model_study

    t0 = time.perf_counter()
    study = core_model_study(get_rotor(args.rotor), collectives=_numbers("collectives", args.collectives),
                             cores=[c for c in args.cores.split(",") if c], core_sizes=args.core_sizes,
                             revolutions=args.revolutions, settings=_settings_from_args(args), out_dir=args.out,
                             progress=not args.no_progress, provenance=_provenance(args))
    print(f"wrote {args.out}/core_models.json, .md, .png in {time.perf_counter() - t0:.0f} s", file=sys.stderr)
    for r in study["runs"]:
        size = "" if r["core_over_chord"] is None else f" r_c0/c={r['core_over_chord']:g}"
        print(f"{r['collective_deg']:5.1f} deg  {r['model']:6s} {r['core']:10s}{size:14s} C_T {r['CT']:.5f}  "
              f"FM {r['FM']:.3f}  {r['wall_time_s']:6.0f} s{'  (transient)' if r['transient'] else ''}")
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


def cmd_fidelity(args):
    from .fidelity import fidelity_table, plot_fidelity

    if args.replot:
        if not args.plot:
            raise ValueError("--replot needs --plot FILE.png: it only draws an earlier record")
        with open(args.replot) as f:
            table = json.load(f)
        if "presets" not in table or "reference" not in table:
            raise ValueError(f"replot={args.replot!r} is not a `rotor-gym fidelity --json` record (no presets and reference)")
        plot_fidelity(table, args.plot)
        print(f"wrote {args.plot}", file=sys.stderr)
        return 0
    names = [n.strip() for n in args.presets.split(",") if n.strip()]
    reference = None
    if args.reference_json:
        with open(args.reference_json) as f:
            data = json.load(f)
        reference = data.get("reference", data)
        if "CT_oge" not in reference:
            raise ValueError(f"reference_json={args.reference_json!r} holds no 'reference' with CT_oge")
    table = fidelity_table(names, reference=reference, reference_revolutions=args.reference_revolutions,
                           progress=None if args.json else (lambda msg: print(msg, file=sys.stderr)))
    if args.reference_json:
        kept = ("git_commit", "git_dirty", "machine", "wall_s", "command")
        table["reference_source"] = {"file": args.reference_json, **{k: data.get(k) for k in kept}}
    if args.plot:
        plot_fidelity(table, args.plot)
        print(f"wrote {args.plot}", file=sys.stderr)
    if args.json:
        table.update(_provenance(args))
        print(json.dumps(table, indent=1, allow_nan=False))
        return 0
    ref = table["reference"]
    heights = list(ref["T_over_T_oge"])
    head = f"{'settings':>16s} {'C_T OGE':>9s} " + " ".join(f"{'z/R ' + h:>9s}" for h in heights)
    print(head + f" {'slope':>8s} {'sink':>8s} {'steps/s':>8s} {'x real':>6s}")

    def row(name, m, rate):
        cells = " ".join(f"{m['T_over_T_oge'][h]:9.4f}" for h in heights)
        return (f"{name:>16s} {m['CT_oge']:9.6f} {cells} {100 * m['collective_slope']:7.2f}% "
                f"{100 * m['sink_rate_response']:7.2f}% {rate:>8s}")

    for name, m in table["presets"].items():
        print(row(name, m, f"{m['env_steps_per_s']:.0f}") + f" {m['real_time_factor']:6.2f}")
    print(row("solver defaults", ref, "-"))
    print("errors against the solver defaults (C_T; increment T/T_OGE - 1 at each height; slope):")
    for name, m in table["presets"].items():
        e = m["error"]
        inc = " ".join(f"{100 * e['increment'].get(h, float('nan')):+8.1f}%" for h in heights)
        print(f"{name:>16s} {100 * e['CT_oge']:+8.1f}% {inc} {100 * e['collective_slope']:+7.1f}%")
    return 0


def _solver_arguments(p, revolutions_help: str = "rotor revolutions of each run", revolutions: float = 10.0) -> None:
    """The solver settings every run-making command takes (see _settings_from_args)."""
    p.add_argument("--revolutions", type=float, default=revolutions, help=revolutions_help)
    p.add_argument("--dpsi", type=float, default=10.0, help="azimuth step, deg")
    p.add_argument("--n-spanwise", type=int, default=12, help="spanwise rings per blade")
    p.add_argument("--n-chordwise", type=int, default=4, help="chordwise rings per blade")
    p.add_argument("--cd0", type=float, default=0.0, help="uniform profile-drag coefficient (0: inviscid)")
    p.add_argument("--precision", choices=PRECISIONS, default=None,
                   help="particle-kernel arithmetic (default: float64, or the preset's with --fidelity)")
    p.add_argument("--integrator", choices=tuple(INTEGRATORS), default=None,
                   help="time integrator of the wake's positions (default: euler, or the preset's)")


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
    _solver_arguments(h, "rotor revolutions to run")
    h.add_argument("--climb-velocity", type=float, default=0.0, help="axial climb velocity, m/s")
    h.add_argument("--ramp-revolutions", type=float, default=1.0, help="start-up collective ramp, revolutions")
    h.add_argument("--average-revolutions", type=float, default=None,
                   help="the loads are means over this many last revolutions (default: the last one; the "
                        "converged figure of a 20-revolution run: 10)")
    h.add_argument("--height", type=float, default=None, metavar="Z_OVER_R",
                   help="hub height over the ground in rotor radii (omit: out of ground effect)")
    h.add_argument("--thrust-coefficient", type=float, default=None, metavar="CT_TARGET",
                   help="trim the collective to this C_T (the --collective value is the first guess)")
    h.add_argument("--fidelity", choices=tuple(FIDELITY_NAMES), default=None,
                   help="use the solver settings of this RotorGroundEffect-v0 fidelity (replaces --dpsi, --n-spanwise, --n-chordwise)")
    h.add_argument("--wake", choices=("vorton", "free", "panel", "prescribed"), default="vorton",
                   help="vorton (or free): the free vortex-particle wake; panel: the free vortex-ring wake over "
                        "the whole wake age; prescribed: Landgrebe's hover wake, converged on thrust (hover out "
                        "of ground effect only)")
    h.add_argument("--wake-age", type=float, default=None, metavar="REVS",
                   help="wake age at which the free wake ends, revolutions (default 8; faded over the last)")
    h.add_argument("--core", choices=("lamb-oseen", "scully", "vatistas"), default=None,
                   help="core model of the vortex filaments (default: vatistas, n = 2)")
    h.add_argument("--core-size", type=_core_size, default=None, metavar="R_C0_OVER_CHORD",
                   help="initial core radius of the wake filaments over the tip chord (default 0.05), or 'bound' "
                        "for the bound filaments' core")
    h.add_argument("--core-growth", choices=("on", "off"), default=None,
                   help="grow the wake's cores with age, Squire / Bhagwat-Leishman: the panel wake's filaments, or "
                        "the vorton wake's buffer filaments and particles (default: on)")
    h.add_argument("--relaxation-scheme", choices=RELAXATION_SCHEMES, default=None,
                   help="how the particles' strengths are relaxed towards the local vorticity: keeping only their "
                        "component along it (projection, the default) or their length (magnitude, Pedrizzetti's form)")
    h.add_argument("--wake-revolutions", type=float, default=20.0,
                   help="length of the prescribed wake, revolutions (with --wake prescribed)")
    h.add_argument("--json", action="store_true", help="print exactly one JSON object on stdout")
    h.add_argument("--vtk", metavar="DIR", help="write blades.vtu and particles.vtu into DIR")
    h.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    h.set_defaults(func=cmd_hover)

    g = sub.add_parser("ground-effect", help="sweep hub heights: thrust or power ratio in ground effect")
    g.add_argument("--rotor", default="caradonna-tung")
    g.add_argument("--heights", default="0.5,0.75,1,1.5,2,3", help="comma-separated z/R values")
    g.add_argument("--collective", type=float, default=8.0, help="fixed collective, deg (first guess when trimming)")
    g.add_argument("--thrust-coefficient", type=float, default=None, help="fixed thrust: trim every run to this C_T")
    _solver_arguments(g, "rotor revolutions of each run (default 20: the 8 deg wake's C_T drifts until about the 15th)",
                      revolutions=20.0)
    g.add_argument("--average-revolutions", type=float, default=5.0,
                   help="the figures are means over this many last revolutions of each run; the trim's "
                        "convergence is judged on the same window")
    g.add_argument("--jobs", type=int, default=1, help="run the heights in this many processes of one thread each")
    g.add_argument("--json", action="store_true", help="print exactly one JSON object on stdout")
    g.add_argument("--plot", metavar="FILE.png", help="write the ratio beside Cheeseman-Bennett and Hayden")
    g.add_argument("--no-progress", action="store_true")
    g.set_defaults(func=cmd_ground_effect)

    cl = sub.add_parser("climb", help="axial climb at fixed collective: C_T and C_P against climb ratio, beside "
                                      "BEMT and momentum theory")
    cl.add_argument("--rotor", default="caradonna-tung")
    cl.add_argument("--collective", type=float, default=12.0,
                    help="fixed collective, deg (high enough for thrust at every climb ratio)")
    cl.add_argument("--climb-ratios", default="0,0.02,0.04,0.06,0.08,0.1",
                    help="comma-separated V_c/(Omega R); hover (0) is always run")
    _solver_arguments(cl)
    cl.add_argument("--average-revolutions", type=float, default=None,
                    help="the vortex runs' figures are means over this many last revolutions (default: the last one)")
    cl.add_argument("--json", action="store_true", help="print exactly one JSON object on stdout")
    cl.add_argument("--plot", metavar="FILE.png", help="C_T and C_P against climb ratio, every model")
    cl.add_argument("--no-progress", action="store_true")
    cl.set_defaults(func=cmd_climb)

    st = sub.add_parser("study", help="the thesis's study: the panel wake under each core model beside the "
                                      "vorton wake (C_T histories, C_T, C_Q, FM, tip-vortex paths, wall time)")
    st.add_argument("name", choices=("core-models",))
    st.add_argument("--rotor", default="caradonna-tung")
    st.add_argument("--out", default="study-core-models", metavar="DIR", help="where the JSON, markdown and PNG go")
    st.add_argument("--collectives", default="5,8,12")
    st.add_argument("--cores", default="lamb-oseen,scully,vatistas")
    st.add_argument("--core-sizes", type=_core_sizes, default="bound", metavar="R_C0_OVER_CHORD,...",
                    help="initial wake cores over the tip chord ('bound': the bound filaments' core)")
    _solver_arguments(st)
    st.add_argument("--no-progress", action="store_true")
    st.set_defaults(func=cmd_study)

    f = sub.add_parser("fidelity", help="each fidelity preset against the solver at its defaults: C_T, ground "
                                        "effect, collective slope, sink-rate response, env steps/s")
    f.add_argument("--presets", default="fast,default,coarse-tip,resolved-tip,half-step,fine", help="comma-separated preset names")
    f.add_argument("--reference-revolutions", type=float, default=20.0,
                   help="length of each solver-defaults run (mean of its last 10 revolutions)")
    f.add_argument("--reference-json", metavar="FILE",
                   help="take the solver-defaults reference from an earlier `rotor-gym fidelity --json`")
    f.add_argument("--json", action="store_true", help="print one JSON object")
    f.add_argument("--plot", metavar="FILE.png", help="error against steps/s")
    f.add_argument("--replot", metavar="FILE.json", help="only draw --plot from an earlier `--json` record")
    f.set_defaults(func=cmd_fidelity)

    c = sub.add_parser("compare", help="C_T of momentum theory, BEMT, the prescribed wake and the vorton wake "
                                       "side by side")
    c.add_argument("--rotor", default="caradonna-tung")
    c.add_argument("--collectives", default="0,2,5,8,10,12", help="comma-separated collectives, deg")
    c.add_argument("--models", default=",".join(("momentum", "bemt", "prescribed", "vorton")),
                   help="comma-separated subset of momentum,bemt,prescribed,vorton")
    c.add_argument("--heights", default=None, metavar="Z_OVER_R,...",
                   help="also T_IGE/T_OGE at these hub heights: the vorton wake beside Cheeseman-Bennett")
    _solver_arguments(c, "length of each vorton-wake run")
    c.add_argument("--json", action="store_true", help="print exactly one JSON object on stdout")
    c.add_argument("--plot", metavar="FILE.png", help="C_T against collective, every model")
    c.add_argument("--no-progress", action="store_true")
    c.set_defaults(func=cmd_compare)

    b = sub.add_parser("bench", help="kernel throughput, hover steps/s, compile time, memory")
    b.add_argument("--json", action="store_true")
    b.add_argument("--quick", action="store_true", help="small sizes (a smoke run, not for reporting)")
    b.add_argument("--revolutions", type=float, default=10.0, help="length of the timed hover run")
    b.set_defaults(func=cmd_bench)
    return p


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    args.argv = list(sys.argv[1:] if argv is None else argv)
    try:
        return args.func(args)
    except ValueError as exc:
        print(f"rotor-gym: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except SolverDivergenceError as exc:
        print(f"rotor-gym: error: {exc}", file=sys.stderr)
        return EXIT_DIVERGED


if __name__ == "__main__":
    sys.exit(main())
