"""The ablation of what lets PPO learn to land: the decision interval and the shaping's form,
each alone and together, on the same training seeds.

    python -m agents.ablation --seeds 0 1 2 --out agents/results/ablation
    python -m agents.report agents/results/ablation/*/evaluation.json --json agents/results/ablation.json \\
        --curves agents/results/ablation.png --solver-steps

Four arms, trained with agents.train and evaluated (final models, agents.evaluate) on the
same --episodes seeds from 1000, on --fidelity (default: the bemt twin, which has the
vortex presets' observation, action, reward, dynamics and LandingConfig, and where a run is
minutes, not half an hour):

    k1            RotorGroundEffect-v0, one solver step a decision (agents/hyperparams/ppo_v0.yml:
                  ppo.yml's learner at the same horizons in seconds and the same flight per
                  update), the shaping Phi(s') - Phi(s)
    k1_invariant  the same with the policy-invariant shaping gamma Phi(s') - Phi(s), Phi = 0 at
                  terminal states (Ng, Harada & Russell 1999; shaping_gamma = ppo.yml's gamma
                  ** (1/8) per solver step)
    k8            RotorGroundEffect-v1, 8 solver steps a decision (ppo.yml): the shipped design
    k8_invariant  -v1 with the policy-invariant shaping

Every arm flies the same flight time: --timesteps decisions at k8 (default: ppo.yml's),
8 times as many at k1; training-time evaluations every --eval-freq decisions at k8 (as many
solver steps at k1). Each run goes to OUT/<arm>_seed<N>/ (agents.train's files and
evaluation.json, row <arm>_seed<N>); an arm whose evaluation.json exists is not run again,
so an interrupted ablation goes on where it stopped.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from agents.common import ENV_ID, STEP_ENV_ID, evaluate_run, load_hyperparams, train_run
from rotor_gym.envs import DECISION_INTERVAL_V1
from rotor_gym.fidelity import ENV_FIDELITIES

V0_HYPERPARAMS = Path(__file__).resolve().parent / "hyperparams" / "ppo_v0.yml"
# arm: (env id, hyperparameter file (None: ppo.yml), policy-invariant shaping)
ARMS = {"k1": (STEP_ENV_ID, V0_HYPERPARAMS, False), "k1_invariant": (STEP_ENV_ID, V0_HYPERPARAMS, True),
        "k8": (ENV_ID, None, False), "k8_invariant": (ENV_ID, None, True)}


def step_gamma() -> float:
    """The discount per solver step of the shipped agent: ppo.yml's gamma per decision ** (1/8)."""
    return load_hyperparams(env_id=ENV_ID)["gamma"] ** (1.0 / DECISION_INTERVAL_V1)


def arm_argv(arm: str, seed: int, args) -> list[str]:
    """agents.train's arguments for one arm and seed."""
    env_id, hyperparams, invariant = ARMS[arm]
    scale = DECISION_INTERVAL_V1 if env_id == STEP_ENV_ID else 1
    argv = ["--env-id", env_id, "--seed", str(seed), "--fidelity", args.fidelity, "--no-progress",
            "--eval-freq", str(args.eval_freq * scale), "--eval-episodes", str(args.eval_episodes),
            "--vec-env", args.vec_env, "--out", str(args.out / f"{arm}_seed{seed}")]
    if args.timesteps is not None:  # else the yml's: 5e4 decisions at k8, 4e5 at k1
        argv += ["--timesteps", str(args.timesteps * scale)]
    if hyperparams is not None:
        argv += ["--hyperparams", str(hyperparams)]
    if invariant:
        argv += ["--set", f"shaping_gamma={step_gamma()!r}"]
    if args.n_steps is not None:
        argv += ["--n-steps", str(args.n_steps * scale)]
    return argv + (["--allow-dirty"] if args.allow_dirty else [])


def run(args) -> list[Path]:
    """Train and evaluate every arm on every seed not done yet; the evaluation files."""
    files = []
    for seed in args.seeds:
        for arm in args.arms:
            d = args.out / f"{arm}_seed{seed}"
            path = d / "evaluation.json"
            if not path.exists():
                train_run(arm_argv(arm, seed, args))
                evaluate_run(f"{arm}_seed{seed}", d / "model.zip", args.fidelity, args.episodes, path)
            files.append(path)
    return files


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    p.add_argument("--arms", nargs="+", choices=list(ARMS), default=list(ARMS))
    p.add_argument("--fidelity", default="bemt", choices=ENV_FIDELITIES)
    p.add_argument("--timesteps", type=int, default=None,
                   help="decisions at k8 (k1: 8 times as many); default: the yml files' n_timesteps")
    p.add_argument("--eval-freq", type=int, default=2_500, help="training-time evaluations every this many k8 decisions")
    p.add_argument("--eval-episodes", type=int, default=5)
    p.add_argument("--episodes", type=int, default=100, help="evaluation episodes per final model")
    p.add_argument("--n-steps", type=int, default=None, help="rollout length per worker at k8 (k1: 8 times); default: the yml's")
    p.add_argument("--vec-env", choices=("subproc", "dummy"), default="dummy",
                   help="dummy (default): the twin's step is cheaper than a worker's round trip")
    p.add_argument("--allow-dirty", action="store_true")
    p.add_argument("--out", type=Path, required=True)
    args = p.parse_args(argv)
    for name in ("timesteps", "eval_freq", "eval_episodes", "episodes", "n_steps"):
        value = getattr(args, name)
        if value is not None and not value > 0:
            p.error(f"--{name.replace('_', '-')}={value} must be > 0")
    return args


def main(argv=None) -> int:
    files = run(parse_args(argv))
    print("\n".join(str(f) for f in files))
    return 0


if __name__ == "__main__":
    sys.exit(main())
