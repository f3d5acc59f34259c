"""Evaluate the heuristic baselines with the same code and seeds as the trained agents.

    python -m agents.baselines --episodes 50 --json agents/results/baselines.json

pd:    the PD sink-rate controller shipped with the package (rotor_gym.envs.controllers.SinkRatePD)
fixed: a fixed collective, --fixed-offset degrees from the hover collective (default -0.5)
"""

from __future__ import annotations

import argparse
import sys

from agents.common import STEP_ENV_ID, limit_threads
from agents.evaluate import add_common_arguments, evaluation_env, make_env, parse_settings, report


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--policies", default="pd,fixed", help="comma-separated: pd, fixed")
    p.add_argument("--fixed-offset", type=float, default=-0.5, help="fixed collective minus hover collective, deg")
    add_common_arguments(p)
    args = p.parse_args(argv)
    if args.episodes < 1:
        p.error(f"--episodes={args.episodes} must be >= 1")
    names = [n.strip() for n in args.policies.split(",") if n.strip()]
    for n in names:
        if n not in ("pd", "fixed"):
            p.error(f"--policies: unknown policy {n!r} (allowed: pd, fixed)")
    limit_threads(1, args.threads)
    from rotor_gym.envs.controllers import FixedCollective, SinkRatePD
    from rotor_gym.evaluation import evaluate

    env_kwargs = evaluation_env(None, args.fidelity, parse_settings(args.set))[1]
    env = make_env(STEP_ENV_ID, env_kwargs)  # the PD acts at every solver step, as designed
    seeds = range(args.seed_start, args.seed_start + args.episodes)
    makers = {"pd": lambda: SinkRatePD(env), "fixed": lambda: FixedCollective(env, args.fixed_offset)}
    results = {n: evaluate(env, makers[n](), seeds, progress=True) for n in names}
    env.close()
    report(results, args, {"fixed_offset_deg": args.fixed_offset}, STEP_ENV_ID, env_kwargs)
    return 0


if __name__ == "__main__":
    sys.exit(main())
