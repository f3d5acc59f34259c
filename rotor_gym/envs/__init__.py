"""Gymnasium environments; importing rotor_gym registers RotorGroundEffect-v0."""

from gymnasium.envs.registration import register, registry

from .landing import FIDELITIES, LandingConfig, RotorGroundEffectEnv

ENV_ID = "RotorGroundEffect-v0"

if ENV_ID not in registry:
    register(
        id=ENV_ID,
        entry_point="rotor_gym.envs.landing:RotorGroundEffectEnv",
        max_episode_steps=2000,
        # about the PD baseline's mean return on evaluation seeds 1000-1049 at the fast
        # fidelity (89.9; agents/results/baselines.json): a policy at or above it is "solved".
        # The shipped PPO policy (agents/results/ppo_seed0/best_model.zip) scored 93.2.
        reward_threshold=90.0,
        kwargs={"fidelity": "default"},
    )

__all__ = ["RotorGroundEffectEnv", "LandingConfig", "FIDELITIES", "ENV_ID"]
