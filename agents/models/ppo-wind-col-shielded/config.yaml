config:
  algo: ppo
  env_id: UAVTerrain-v0
  timesteps: 5000000
  seed: 3
  env_kwargs:
    max_steps: 300
    alt_scale_m: 200.0
    coarse_size: 7
    coarse_stride: 4.0
    last_action: true
    field_sensor: bestcost-field
    dem:
    - jacksboro
    - N27E086.hgt
    - gh_N42E001.hgt.zip
    - gh_S29W072.hgt.zip
    - gh_N50E011.hgt.zip
    - N49W123.tif
    - S36E149.tif
    gusts:
      rate_per_min: 2
      amplitude_mps:
      - 2
      - 8
    wind_sensor: true
    wind_column: true
    shield_legs: 3
    generator:
      wind:
        speed_mps:
        - 5.0
        - 15.0
      objective: time
    turbulence:
    - light
    - moderate
    - severe
  shaping: bestcost-field
  bc: null
  bc_episodes: 20
  dagger_rounds: 0
  bc_expert: null
  bc_epochs: 10
  bc_scenarios: 0
  eval_freq: 400000
  eval_scenarios: 42
  checkpoint_freq: 1000000
  hyperparams:
    pool_size: 512
    pool_refresh: 16
    learning_rate: 0.0001
    learning_rate_final: 0.0
  vec: native
  device: cpu
  init_from: ppo-wind-col-strong
resolved_hyperparams:
  n_envs: 256
  pool_size: 512
  pool_refresh: 16
  torch_threads: 2
  policy: MlpPolicy
  n_steps: 64
  batch_size: 4096
  n_epochs: 3
  learning_rate: 0.0001
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.0
  clip_range: 0.2
  policy_kwargs:
    net_arch:
    - 128
    - 128
  learning_rate_final: 0.0
device_used: cpu
versions:
  stable_baselines3: 2.9.2
  gymnasium: 1.4.0
  torch: 2.13.0+cpu
  numpy: 2.4.6
  uav_env: 0.1.0
