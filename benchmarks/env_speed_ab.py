"""Environment steps/s of this tree against an earlier commit, side by side in one process.

    python benchmarks/env_speed_ab.py BASE_REV OUT.json [--fidelity default fast] \
        [--blocks 20] [--steps-per-block 60] [--threads 2] [--actions random|pd]

The package as it was at BASE_REV is unpacked (`git archive`) under another name and both
environments are built at each preset. They are stepped in alternating blocks of the same
uniformly random actions (which of the two goes first alternates too), so that both see the
machine in the same state: on a shared machine whose speed drifts over minutes, the ratio of
two separate runs measures the drift. Reported per preset: the median steps/s of each over
the blocks, the median and quartiles of the block-by-block ratio, and whether the two
rollouts stayed bit-identical (observations and rewards), which they do when the change did
not touch the arithmetic. The record carries the machine and both revisions.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from _revisions import unpack



def compare(fidelity: str, base_mod, new_mod, blocks: int, per_block: int, seed: int = 0,
            actions: str = "random") -> dict:
    from rotor_gym.envs.controllers import SinkRatePD

    envs = {"base": base_mod.RotorGroundEffectEnv(fidelity=fidelity),
            "new": new_mod.RotorGroundEffectEnv(fidelity=fidelity)}
    obs = {k: e.reset(seed=seed)[0] for k, e in envs.items()}
    pilots = {k: SinkRatePD(e) for k, e in envs.items()}
    for pilot in pilots.values():
        pilot.reset()
    same = bool(np.array_equal(obs["base"], obs["new"]))
    rng = np.random.default_rng(seed)
    rates = {k: [] for k in envs}
    for blk in range(blocks + 1):  # block 0 warms both up and is not counted
        commands = rng.uniform(-1.0, 1.0, size=(per_block, 1)).astype(np.float32)
        trace = {}
        for k in (("base", "new") if blk % 2 else ("new", "base")):
            env, pilot, out = envs[k], pilots[k], []
            t0 = time.perf_counter()
            for command in commands:
                a = pilot(obs[k]) if actions == "pd" else command
                obs[k], r, terminated, truncated, _ = env.step(a)
                out.append((obs[k], r))
                if terminated or truncated:
                    obs[k] = env.reset(seed=seed + 1 + blk)[0]
                    pilot.reset()
            if blk:
                rates[k].append(per_block / (time.perf_counter() - t0))
            trace[k] = out
        same = same and all(np.array_equal(ob, on) and rb == rn
                            for (ob, rb), (on, rn) in zip(trace["base"], trace["new"]))
    ratios = [n / b for n, b in zip(rates["new"], rates["base"])]
    return {"steps_per_s_median": {k: statistics.median(v) for k, v in rates.items()},
            "ratio_median": statistics.median(ratios), "ratio_quartiles": statistics.quantiles(ratios, n=4),
            "blocks": blocks, "steps_per_block": per_block, "actions": actions, "bit_identical_rollouts": same}


def main(argv) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("base_rev")
    p.add_argument("out")
    p.add_argument("--fidelity", nargs="+", default=["default", "fast"])
    p.add_argument("--blocks", type=int, default=20)
    p.add_argument("--steps-per-block", type=int, default=60)
    p.add_argument("--threads", type=int, default=None, help="numba threads (default: NUMBA_NUM_THREADS or all cores)")
    p.add_argument("--actions", choices=("random", "pd"), default="random")
    args = p.parse_args(argv)
    if args.blocks < 4 or args.steps_per_block < 1:
        p.error(f"--blocks must be >= 4 and --steps-per-block >= 1, got {args.blocks}, {args.steps_per_block}")
    if args.threads is not None:
        os.environ["NUMBA_NUM_THREADS"] = str(args.threads)

    import rotor_gym.envs.landing as new_mod
    from rotor_gym.bench import machine, source_revision
    from rotor_gym.io.files import write_json

    with tempfile.TemporaryDirectory() as tmp:
        base_commit = unpack(args.base_rev, Path(tmp), "rotor_gym_base")
        sys.path.insert(0, tmp)
        import rotor_gym_base.envs.landing as base_mod

        record = {"command": "python benchmarks/env_speed_ab.py " + " ".join(argv), "machine": machine(),
                  "revision": source_revision(), "base_commit": base_commit, "results": {}}
        for fidelity in args.fidelity:
            record["results"][fidelity] = compare(fidelity, base_mod, new_mod, args.blocks, args.steps_per_block,
                                                 actions=args.actions)
            print(fidelity, record["results"][fidelity], flush=True)
            write_json(args.out, record)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
