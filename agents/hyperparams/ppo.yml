# PPO for RotorGroundEffect-v0, in rl-zoo3 format (keyed by the env id).
# agents/train_ppo.py reads this same file, so both routes train the same agent.
#
#   python -m rl_zoo3.train --algo ppo --env RotorGroundEffect-v0 --gym-packages rotor_gym \
#       --conf-file agents/hyperparams/ppo.yml
#
# Why these values:
# - fidelity "short-wake": the preset the shipped policies were trained on (it was called
#   "fast" until the presets were chosen by measurement, see rotor_gym/fidelity.py): the
#   solver at 30 deg azimuth steps with a 2-revolution wake, about 4 ms of flight per
#   step; a landing takes 800-1100 steps. Its wake is too short for the validated ground
#   effect; retraining on the registered preset is the next agents' issue.
# - gamma 0.995: the discount horizon (200 steps, 0.8 s, about 16 rotor revolutions)
#   spans the wake's response to a collective change (a few revolutions) and the last
#   stretch of a descent; the potential-based shaping carries the longer horizon.
# - log_std_init -1: collective noise of about 0.37 of the half range (2.2 deg) at the
#   start, not 6 deg; each jump in collective sheds a starting vortex.
# - n_timesteps 1e5, and the shipped policy is the best model of the training-time
#   evaluations (EvalCallback, 5 episodes every 25 000 steps on seeds 10000.., apart from the
#   test seeds): with this reward PPO lands softly within 25 000-75 000 steps and then drifts
#   into hovering near the ground (a 1.5e5-step run; with gamma 0.999 or a step cost of 0.01
#   it hovered or crashed from the start), so more steps do not give a better policy.
# - n_envs 2: one worker per core of the 2-core reference machine, one numba thread each.
RotorGroundEffect-v0:
  env_kwargs:
    fidelity: short-wake
  n_envs: 2
  n_timesteps: !!float 1e5
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  n_steps: 1024
  batch_size: 128
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(log_std_init=-1.0, net_arch=dict(pi=[64, 64], vf=[64, 64]))"
