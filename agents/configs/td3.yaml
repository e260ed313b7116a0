UAVTerrain-v0:
  n_envs: 4
  policy: MlpPolicy
  learning_rate: 1.0e-3
  buffer_size: 100000
  learning_starts: 1000
  batch_size: 256
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  action_noise: {normal: 0.1}
  policy_kwargs: {net_arch: [128, 128]}
