# SAC for RotorGroundEffect-v1, in rl-zoo3 format (keyed by the env id): the off-policy
# baseline beside PPO. agents/train.py --algo sac reads this same file.
#
#   python -m rl_zoo3.train --algo sac --env RotorGroundEffect-v1 --gym-packages rotor_gym \
#       --conf-file agents/hyperparams/sac.yml
#
# Why these values (set before the search; the Optuna search on the bemt twin,
# agents/results/optuna/sac_bemt, found none of its 17 trials better, so they stay):
# - the task's side as in ppo.yml: fidelity "default" (the registered preset), 8 solver steps
#   a decision, gamma 0.99 per decision (a 100-decision, 3.2 s horizon: a landing is 60-170
#   decisions), observations and rewards normalised by VecNormalize (the replay buffer keeps
#   raw transitions and normalises them with the current statistics when it samples), the
#   same 5e4 decisions, 2 workers with one numba thread each on the 2-core machine.
# - the learner's side from Haarnoja et al. (2018, "Soft Actor-Critic Algorithms and
#   Applications"): two 256x256 Q networks and policy, Adam 3e-4, batch 256, Polyak 0.005,
#   the entropy coefficient learned towards the target -dim(A) = -1, one gradient step per
#   transition (train_freq 1 with 2 workers gives 2 transitions a call: gradient_steps 2).
# - buffer_size 1e5: larger than the run, so nothing is forgotten.
# - learning_starts 1000: decisions of uniform random collective (4 to 16 episodes of 60 to
#   250 decisions) before the first update.
RotorGroundEffect-v1:
  env_kwargs:
    fidelity: default
  n_envs: 2
  n_timesteps: !!float 5e4
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  learning_rate: !!float 3e-4
  buffer_size: 100000
  learning_starts: 1000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 2
  ent_coef: auto
  policy_kwargs: "dict(net_arch=[256, 256])"
