# MaskablePPO (sb3-contrib) on the discrete env, with the env's action_masks(); the native layout of ppo.yaml (its
# 3 epochs taken over from PPO's recipe runs, not from discrete ones).
UAVTerrainDiscrete-v0:
  n_envs: 256
  pool_size: 256
  pool_refresh: 8
  torch_threads: 2
  policy: MlpPolicy
  n_steps: 64
  batch_size: 4096
  n_epochs: 3
  learning_rate: 3.0e-4
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.01
  policy_kwargs: {net_arch: [128, 128]}
