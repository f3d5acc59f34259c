# PPO for RotorGroundEffect-v0 (one solver step a decision, 4 ms of flight), in rl-zoo3
# format: the arm of the ablation (agents/ablation.py) that takes away the decision interval
# and nothing else. It is ppo.yml's learner moved to the 8-times finer decision clock:
#
#   python -m agents.train --env-id RotorGroundEffect-v0 --hyperparams agents/hyperparams/ppo_v0.yml ...
#
# - gamma 0.99 ** (1/8) = 0.998744 and gae_lambda 0.95 ** (1/8) = 0.993609 per decision: the
#   same discount and advantage horizons in seconds of flight as ppo.yml's 0.99 and 0.95 per
#   8-step decision (3.2 s, 0.6 s), so that the horizon is not what changes.
# - n_steps 256 x 8 and batch_size 64 x 8: each update sees the same 16 s of flight per worker
#   in the same 8 minibatches, and 8 x 5e4 decisions are the same 1600 s of flight in the
#   same 98 updates; the networks, learning rate, clipping and noise are ppo.yml's.
# - Not the design before the decision interval (gamma 0.995 per step, a 0.8 s horizon):
#   that one is a third arm's question, the horizon's.
RotorGroundEffect-v0:
  env_kwargs:
    fidelity: default
  n_envs: 2
  n_timesteps: !!float 4e5
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  n_steps: 2048
  batch_size: 512
  n_epochs: 10
  gamma: 0.9987444968227265
  gae_lambda: 0.993608849045455
  learning_rate: !!float 3e-4
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(log_std_init=-1.0, net_arch=dict(pi=[64, 64], vf=[64, 64]))"
