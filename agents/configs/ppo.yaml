# PPO hyperparameters per env id (rl-baselines3-zoo style). Keys other than n_envs, policy and policy_kwargs are
# PPO's constructor arguments.
UAVTerrain-v0:
  n_envs: 8
  policy: MlpPolicy
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  learning_rate: 3.0e-4
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.0
  clip_range: 0.2
  policy_kwargs: {net_arch: [128, 128]}
UAVTerrainDiscrete-v0:
  n_envs: 8
  policy: MlpPolicy
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  learning_rate: 3.0e-4
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.01
  policy_kwargs: {net_arch: [128, 128]}
