"""Evaluate landing policies on RotorGroundEffect-v0 with one set of metrics.

Every policy (the PD baseline, a fixed collective, a trained PPO agent) is a callable
obs -> action run on the raw environment (with its time limit) over the same seeds, so the
rows of a results table differ only in the policy.

Per episode: return, success (soft touchdown), touchdown speed, time to land, collective
activity (mean |d collective/dt|), and the thrust fluctuation over the last rotor
revolutions before the episode ended (standard deviation over mean of the thrust).
"""

from __future__ import annotations

import math
import statistics

import numpy as np

from .solver.result import _finite_or_none as finite_or_none  # noqa: F401 (re-exported)


def run_episode(env, policy, seed: int, fluctuation_revolutions: float = 2.0, max_steps: int = 100_000) -> dict:
    """One seeded episode of `policy(obs) -> action`; returns its metrics (plain floats, NaN
    where undefined). `max_steps` stops an env that has no time limit of its own."""
    obs, _ = env.reset(seed=seed)
    if hasattr(policy, "reset"):
        policy.reset()
    base = env.unwrapped
    k = int(getattr(base.config, "control_interval_steps", 1))
    dt = base.sim_dt * k  # flight time of one env step (a decision interval of k solver steps)
    steps_per_rev = max(1, int(round(2.0 * math.pi / (base.rotor.omega_rad_s * dt))))
    window = max(1, int(round(fluctuation_revolutions * steps_per_rev)))
    thrust, collective = [], [base.collective]
    total = 0.0
    info: dict = {}
    terminated = truncated = False
    while not (terminated or truncated) and len(thrust) < max_steps:
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        total += reward
        thrust.append(info["thrust_n"])
        collective.append(info["collective_deg"])
    steps = len(thrust)
    last = np.asarray(thrust[-window:])
    touchdown_speed = info.get("touchdown_speed_m_s", float("nan"))
    landed = bool(terminated and math.isfinite(touchdown_speed))
    return {
        "seed": int(seed),
        "return": float(total),
        "steps": steps,
        "is_success": bool(info.get("is_success", False)),
        "landed": landed,
        "touchdown_speed_m_s": float(touchdown_speed),
        "time_to_land_s": float(base.t) if landed else float("nan"),
        "collective_activity_deg_s": float(np.mean(np.abs(np.diff(collective))) / dt),
        "thrust_fluctuation": float(np.std(last) / abs(np.mean(last))) if last.size > 1 else float("nan"),
        "failure": info.get("failure", "time_limit" if truncated else None),
    }


def _mean(values):
    v = [x for x in values if math.isfinite(x)]
    return statistics.fmean(v) if v else float("nan")


def summarize(episodes: list[dict]) -> dict:
    """Success rate and means over the episodes (touchdown speed and time over landings)."""
    speeds = [e["touchdown_speed_m_s"] for e in episodes]
    finite_speeds = [s for s in speeds if math.isfinite(s)]
    return {
        "episodes": len(episodes),
        "success_rate": sum(e["is_success"] for e in episodes) / len(episodes),
        "landed_rate": sum(e["landed"] for e in episodes) / len(episodes),
        "touchdown_speed_mean_m_s": _mean(speeds),
        "touchdown_speed_max_m_s": max(finite_speeds) if finite_speeds else float("nan"),
        "return_mean": _mean([e["return"] for e in episodes]),
        "time_to_land_mean_s": _mean([e["time_to_land_s"] for e in episodes]),
        "collective_activity_mean_deg_s": _mean([e["collective_activity_deg_s"] for e in episodes]),
        "thrust_fluctuation_mean": _mean([e["thrust_fluctuation"] for e in episodes]),
    }


def evaluate(env, policy, seeds, progress: bool = False) -> dict:
    """Run `policy` on `env` for each seed; returns {"summary": ..., "episodes": [...]}."""
    seeds = list(seeds)
    if not seeds:
        raise ValueError("seeds must hold at least one seed, got none")
    it = seeds
    if progress:
        from tqdm import tqdm

        it = tqdm(seeds, desc="episodes", unit="ep")
    episodes = [run_episode(env, policy, s) for s in it]
    return {"summary": summarize(episodes), "episodes": episodes}


COLUMNS = (("success_rate", "success", "{:.0%}"), ("touchdown_speed_mean_m_s", "v_td mean", "{:.3f}"),
           ("touchdown_speed_max_m_s", "v_td max", "{:.3f}"), ("return_mean", "return", "{:.1f}"),
           ("time_to_land_mean_s", "t_land s", "{:.2f}"), ("collective_activity_mean_deg_s", "dcoll deg/s", "{:.2f}"),
           ("thrust_fluctuation_mean", "T fluct", "{:.4f}"))


def format_table(rows: dict[str, dict]) -> str:
    """A Markdown table, one row per policy name, from summaries."""
    head = "| policy | " + " | ".join(c[1] for c in COLUMNS) + " |"
    sep = "|---|" + "---|" * len(COLUMNS)
    lines = [head, sep]
    for name, s in rows.items():
        cells = []
        for key, _, fmt in COLUMNS:
            v = s[key]
            cells.append("n/a" if isinstance(v, float) and not math.isfinite(v) else fmt.format(v))
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


class SB3Policy:
    """A saved Stable-Baselines3 model and its VecNormalize statistics as obs -> action.

    The statistics are loaded with training=False and norm_reward=False, so evaluation
    neither updates them nor rescales rewards; the policy acts deterministically.
    """

    def __init__(self, model_path, vecnormalize_path=None, env=None, algo: str = "ppo"):
        from pathlib import Path

        import stable_baselines3 as sb3
        from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

        model_path = Path(model_path)
        if not model_path.exists():
            raise FileNotFoundError(f"model_path={model_path} does not exist")
        self.model = getattr(sb3, algo.upper()).load(model_path, device="cpu")
        self.vecnormalize = None
        if vecnormalize_path is not None:
            vecnormalize_path = Path(vecnormalize_path)
            if not vecnormalize_path.exists():
                raise FileNotFoundError(f"vecnormalize_path={vecnormalize_path} does not exist")
            if env is None:
                raise ValueError("env is needed to load VecNormalize statistics")
            venv = DummyVecEnv([lambda: env])
            self.vecnormalize = VecNormalize.load(str(vecnormalize_path), venv)
            self.vecnormalize.training = False
            self.vecnormalize.norm_reward = False

    def __call__(self, obs) -> np.ndarray:
        if self.vecnormalize is not None:
            obs = self.vecnormalize.normalize_obs(obs)
        action, _ = self.model.predict(obs, deterministic=True)
        return np.asarray(action, dtype=np.float32).reshape(1)
