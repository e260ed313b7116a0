UAVTerrainDiscrete-v0:
  n_envs: 4
  policy: MlpPolicy
  learning_rate: 1.0e-4
  buffer_size: 100000
  learning_starts: 1000
  batch_size: 64
  gamma: 0.99
  train_freq: 4
  target_update_interval: 1000
  exploration_fraction: 0.2
  exploration_final_eps: 0.05
  policy_kwargs: {net_arch: [128, 128]}
