# PPO hyperparameters per env id (rl-baselines3-zoo style). Keys other than the run keys (n_envs, policy,
# pool_size, pool_refresh, torch_threads) and policy_kwargs are PPO's constructor arguments. The layout is for the
# native vector env (uav-train --vec native): 256 envs stepped in one kernel call, rollouts of 64 steps (16,384
# samples), 3 epochs of 4 minibatches, the update on 2 torch threads (the rollout's batches stay on one), chosen by
# `python scripts/bench_train.py --sweep` (docs/results/training_sweep.md) and the recipe's learning curves
# (docs/results/training.md: 3 epochs learned as well per step as 4 on two seeds, in 22 % less time); resets draw
# from a pool of 256 scenarios, 8 of them replaced between rollouts.
UAVTerrain-v0:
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
  ent_coef: 0.0
  clip_range: 0.2
  policy_kwargs: {net_arch: [128, 128]}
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
