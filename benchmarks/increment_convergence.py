"""How well the reference's ground-effect increments are converged: the increment
T/T_OGE - 1 of refined runs of the solver defaults (benchmarks/sensitivity.py records, 20
revolutions, the mean of revolutions 11-20), each against its own refined run out of ground
effect, beside the reference's (a benchmarks/fidelity_reference.py record).

    python benchmarks/increment_convergence.py REFERENCE.json OGE.json IGE.json [IGE.json ...]

OGE.json is a sensitivity.py record without --height, each IGE.json one with --height, all at
one collective and of one refinement: their changes must give the same SolverSettings when
applied to the present defaults (so a record made before the defaults changed qualifies when
its change names every field in which it differs from them). Prints one line per height: the increment,
the reference's, their relative difference, the run's drift (revolutions 16-20 against 11-15)
and scatter (the relative standard deviation of its revolution means), and the standard error
of the increment that the two runs' scatters give, relative to the increment (the ten
revolution means taken as independent samples, so it is a lower bound where they correlate).
"""

from __future__ import annotations

import argparse
import json
import math

from rotor_gym.solver.settings import SolverSettings


def _run(path: str) -> tuple[dict, dict]:
    with open(path) as fh:
        record = json.load(fh)
    (run,) = record["runs"]
    return record, run


def _standard_error(ige: dict, oge: dict, increment: float) -> float:
    """Standard error of increment = C_T/C_T_OGE - 1 relative to it, from the relative scatters
    of the two 10-revolution means."""
    n = len(ige["revolution_means"][10:])
    ratio_se = (1.0 + increment) * math.hypot(ige["scatter_11_20"], oge["scatter_11_20"]) / math.sqrt(n)
    return ratio_se / increment


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("reference", help="a benchmarks/fidelity_reference.py JSON")
    p.add_argument("oge", help="the refinement's sensitivity.py record out of ground effect")
    p.add_argument("ige", nargs="+", help="its records at hub heights (sensitivity.py --height)")
    args = p.parse_args(argv)
    with open(args.reference) as fh:
        reference = json.load(fh)["reference"]
    ref_ratio = {float(z): r for z, r in reference["T_over_T_oge"].items()}
    oge_record, oge = _run(args.oge)
    if oge_record["height_over_R"] is not None:
        p.error(f"OGE record {args.oge} has height_over_R={oge_record['height_over_R']}; it must be out of ground effect")
    settings = SolverSettings().with_(**oge["change"])
    rows = []
    for path in args.ige:
        record, run = _run(path)
        z = record["height_over_R"]
        if SolverSettings().with_(**run["change"]) != settings:
            p.error(f"{path} has change {run['change']}, which is not the OGE record's {oge['change']}")
        if record["collective_deg"] != oge_record["collective_deg"]:
            p.error(f"{path} has collective_deg={record['collective_deg']}, the OGE record {oge_record['collective_deg']}")
        if z not in ref_ratio:
            p.error(f"{path}: height_over_R={z} is not a reference height ({sorted(ref_ratio)})")
        rows.append((z, run))
    print(f"change {oge['change']}: C_T out of ground effect {oge['CT_mean_11_20']:.7f} "
          f"(reference {reference['CT_oge']:.7f}, {oge['CT_mean_11_20'] / reference['CT_oge'] - 1:+.1%})")
    print(" z/R    C_T        increment  reference  difference  drift    scatter  standard error")
    for z, run in rows:
        increment = run["CT_mean_11_20"] / oge["CT_mean_11_20"] - 1.0
        ref_increment = ref_ratio[z] - 1.0
        print(f" {z:<5} {run['CT_mean_11_20']:.7f}  {increment:.4f}     {ref_increment:.4f}     "
              f"{increment / ref_increment - 1:+7.1%}    {run['drift_16_20_vs_11_15']:+.2%}   {run['scatter_11_20']:.2%}    "
              f"{_standard_error(run, oge, increment):.1%}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
