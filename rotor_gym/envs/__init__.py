"""Gymnasium environments; importing rotor_gym registers RotorGroundEffect-v0."""

from gymnasium.envs.registration import register, registry

from .landing import FIDELITIES, LandingConfig, RotorGroundEffectEnv

ENV_ID = "RotorGroundEffect-v0"

if ENV_ID not in registry:
    register(
        id=ENV_ID,
        entry_point="rotor_gym.envs.landing:RotorGroundEffectEnv",
        max_episode_steps=2000,
        kwargs={"fidelity": "default"},
    )

__all__ = ["RotorGroundEffectEnv", "LandingConfig", "FIDELITIES", "ENV_ID"]
