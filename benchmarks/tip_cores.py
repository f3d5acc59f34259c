"""The cores the wake's particles are born with, strip by strip, for several time steps and
sub-particle caps.

    python benchmarks/tip_cores.py OUT.json [--collective 5] [--revolutions 6] [--base PRESET] \
        [--case DPSI:MAX_PARTICLES_PER_RING ...] [--change NAME=VALUE[,NAME=VALUE...]]

A ring of the wake buffer becomes up to `max_particles_per_ring` particles along the stream,
each with the core overlap x max(its length along the stream, the ring's width)
(rotor_gym/wake/rings.py). For the outermost strips, whose rings are long and narrow, the cap
decides: their cores follow the azimuth step. This script runs the Caradonna-Tung rotor for
each case (--change: SolverSettings fields as in benchmarks/sensitivity.py, applied to every
case) and records, for the three outermost strips, the cores of the particles younger than a
revolution (median and 5th-95th percentiles, in tip chords). The cases start from the
solver's defaults, or with --base from a fidelity preset's settings (rotor_gym.fidelity). The
record carries the command, the machine and the source revision.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from rotor_gym.bench import machine, source_revision
from rotor_gym.fidelity import FIDELITIES
from rotor_gym.geometry.presets import get_rotor
from rotor_gym.io.files import write_json
from rotor_gym.solver.settings import SolverSettings
from rotor_gym.solver.uvlm import Simulation
from sensitivity import _change  # benchmarks/sensitivity.py, beside this script

CASES = ("10:4", "10:8", "5:4", "5:3", "5:2", "2.5:4")


def _case(text: str) -> tuple[float, int]:
    dpsi, sep, cap = text.partition(":")
    if not sep:
        raise SystemExit(f"tip_cores: --case {text!r} is not DPSI:MAX_PARTICLES_PER_RING")
    return float(dpsi), int(cap)


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("out")
    p.add_argument("--collective", type=float, default=5.0)
    p.add_argument("--revolutions", type=float, default=6.0)
    p.add_argument("--case", nargs="+", default=list(CASES), help="DPSI:MAX_PARTICLES_PER_RING")
    p.add_argument("--change", default="defaults")
    p.add_argument("--base", choices=sorted(FIDELITIES), help="a fidelity preset's settings instead of the defaults")
    args = p.parse_args(argv)
    change = _change(args.change)
    base = FIDELITIES[args.base] if args.base else SolverSettings()
    rotor = get_rotor("caradonna-tung")
    chord = float(rotor.chord_at_m(np.array([rotor.radius_m]))[0])  # the tip chord
    record = {"command": "python benchmarks/tip_cores.py " + " ".join(argv), "machine": machine(),
              **source_revision(), "base": args.base or "solver defaults", "change": change,
              "collective_deg": args.collective,
              "revolutions": args.revolutions, "cases": []}
    for text in args.case:
        dpsi, cap = _case(text)
        settings = base.with_(**{**change, "dpsi_deg": dpsi, "max_particles_per_ring": cap})
        sim = Simulation(rotor, args.collective, settings)
        sim.run(args.revolutions)
        st = sim.state
        young = (st.step_index - st.p_birth) / sim.steps_per_revolution < 1.0
        strips = []
        for tag in range(settings.n_spanwise - 1, settings.n_spanwise - 4, -1):
            sigma = st.p_sigma[(st.p_span == tag) & young] / chord
            strips.append({"strip": tag, "n_young": int(sigma.size),
                           "sigma_over_chord_median": float(np.median(sigma)),
                           "sigma_over_chord_p5": float(np.percentile(sigma, 5)),
                           "sigma_over_chord_p95": float(np.percentile(sigma, 95))})
        record["cases"].append({"dpsi_deg": dpsi, "max_particles_per_ring": cap, "strips": strips})
        write_json(args.out, record)
        print(f"dpsi {dpsi:g}, at most {cap} a ring: outermost strips' cores (median, chords) "
              + " / ".join(f"{s['sigma_over_chord_median']:.3f}" for s in strips), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
