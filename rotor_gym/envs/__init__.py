"""Gymnasium environments; importing rotor_gym registers RotorGroundEffect-v0."""

from gymnasium.envs.registration import register, registry

from .landing import FIDELITIES, LandingConfig, RotorGroundEffectEnv

ENV_ID = "RotorGroundEffect-v0"

if ENV_ID not in registry:
    register(
        id=ENV_ID,
        entry_point="rotor_gym.envs.landing:RotorGroundEffectEnv",
        max_episode_steps=2000,
        # the PD baseline's mean return on evaluation seeds 1000-1049 at the fast fidelity
        # (100.5; agents/results/baselines.json): a policy at or above it is "solved".
        # Shipped PPO seeds scored 50.4 and 19.1 on the same seeds.
        reward_threshold=100.0,
        kwargs={"fidelity": "default"},
    )

__all__ = ["RotorGroundEffectEnv", "LandingConfig", "FIDELITIES", "ENV_ID"]
