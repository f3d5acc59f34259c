# The best trial (0, objective 90.37) of the search in search.json beside this
# file, over sac.yml; written by agents.tune.
RotorGroundEffect-v1:
  env_kwargs:
    fidelity: default
  n_envs: 2
  n_timesteps: 50000
  policy: MlpPolicy
  normalize: '{''norm_obs'': True, ''norm_reward'': True}'
  learning_rate: 0.0003
  buffer_size: 100000
  learning_starts: 1000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 2
  ent_coef: auto
  policy_kwargs: '{''net_arch'': [256, 256]}'
