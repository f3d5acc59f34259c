# The best trial (16, objective 102.81) of the search in search.json beside this
# file, over ppo.yml; written by agents.tune.
RotorGroundEffect-v1:
  env_kwargs:
    fidelity: default
  n_envs: 2
  n_timesteps: 50000
  policy: MlpPolicy
  normalize: '{''norm_obs'': True, ''norm_reward'': True}'
  n_steps: 512
  batch_size: 32
  n_epochs: 20
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: 0.00042627001792375403
  clip_range: 0.3
  ent_coef: 0.0007113263178008666
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: '{''log_std_init'': -1.724230136914712, ''net_arch'': {''pi'': [64,
    64], ''vf'': [64, 64]}}'
