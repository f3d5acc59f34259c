"""Gymnasium environments; importing rotor_gym registers RotorGroundEffect-v0."""

from gymnasium.envs.registration import register, registry

from .landing import FIDELITIES, LandingConfig, RotorGroundEffectEnv

ENV_ID = "RotorGroundEffect-v0"

if ENV_ID not in registry:
    register(
        id=ENV_ID,
        entry_point="rotor_gym.envs.landing:RotorGroundEffectEnv",
        max_episode_steps=2000,
        # the rule: the PD baseline's mean return on the evaluation seeds 1000-1099 at the
        # registered configuration, to one decimal (90.87; agents/results/baselines.json,
        # tests/agents/test_agents.py holds the two together): "solved" is at least as good as
        # the shipped controller
        reward_threshold=90.9,
        kwargs={"fidelity": "default"},
    )

__all__ = ["RotorGroundEffectEnv", "LandingConfig", "FIDELITIES", "ENV_ID"]
