"""Gymnasium environments; importing rotor_gym registers RotorGroundEffect-v0 and -v1.

- ``RotorGroundEffect-v0``: one solver step (4 ms of flight at the `default` preset) per
  action, 2000 steps (8 s).
- ``RotorGroundEffect-v1``: the landing task as the shipped agents learn it, the same
  environment with each action held for 8 solver steps (``control_interval_steps=8``, 32 ms,
  about two thirds of a rotor revolution; rewards summed over them, the observation of the
  last), 250 decisions (8 s). A landing of 2-5 s is 60-170 decisions instead of 500-1350
  steps, within the agents' discount horizon (agents/hyperparams/ppo.yml).

Both return the sum of the solver steps' rewards, so a trajectory scores the same in
either and one threshold serves both. Their limits count actions at the 4 ms step; at a
preset with another step, ``episode_steps(fidelity, control_interval_steps)`` is the
``max_episode_steps`` for the same 8 s of flight.
"""

from gymnasium.envs.registration import register, registry

from .landing import FIDELITIES, FLIGHT_TIME_S, LandingConfig, RotorGroundEffectEnv, episode_steps, step_s

ENV_ID = "RotorGroundEffect-v0"
ENV_ID_V1 = "RotorGroundEffect-v1"
DECISION_INTERVAL_V1 = 8
FLIGHT_STEPS = episode_steps("default")  # 8 s of flight in 4 ms solver steps: 2000

# The rule: the PD baseline's mean return on the evaluation seeds 1000-1099, acting at every
# solver step (its design) on -v0, to one decimal (agents/results/baselines.json;
# tests/agents/test_agents.py holds the two together): "solved" is at least as good as the
# shipped controller.
REWARD_THRESHOLD = 80.6  # PD: 80.60 (84fea25; 81.64 at db8d50b on the default of then, coarse-tip)

_SPECS = {
    ENV_ID: dict(max_episode_steps=FLIGHT_STEPS, kwargs={"fidelity": "default"}),
    ENV_ID_V1: dict(max_episode_steps=FLIGHT_STEPS // DECISION_INTERVAL_V1,
                    kwargs={"fidelity": "default", "control_interval_steps": DECISION_INTERVAL_V1}),
}
for _id, _spec in _SPECS.items():
    if _id not in registry:
        register(id=_id, entry_point="rotor_gym.envs.landing:RotorGroundEffectEnv",
                 reward_threshold=REWARD_THRESHOLD, **_spec)

__all__ = ["RotorGroundEffectEnv", "LandingConfig", "FIDELITIES", "ENV_ID", "ENV_ID_V1", "REWARD_THRESHOLD",
           "FLIGHT_TIME_S", "episode_steps", "step_s"]
