config:
  algo: ppo
  env_id: UAVTerrain-v0
  timesteps: 300000
  seed: 1
  env_kwargs:
    max_steps: 300
    alt_scale_m: 200.0
    dem:
    - jacksboro
    - N27E086.hgt
  shaping: bestcost-field
  bc: isaa
  bc_episodes: 30
  dagger_rounds: 3
  eval_freq: 10000
  eval_scenarios: 10
  checkpoint_freq: 20000
  hyperparams: {}
resolved_hyperparams:
  n_envs: 8
  policy: MlpPolicy
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  learning_rate: 0.0003
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.0
  clip_range: 0.2
  policy_kwargs:
    net_arch:
    - 128
    - 128
versions:
  stable_baselines3: 2.9.2
  gymnasium: 1.4.0
  torch: 2.13.0+cpu
  numpy: 2.4.6
  uav_env: 0.1.0
