config:
  algo: maskable_ppo
  env_id: UAVTerrainDiscrete-v0
  timesteps: 2000000
  seed: 0
  env_kwargs:
    max_steps: 300
    alt_scale_m: 200.0
    coarse_size: 7
    coarse_stride: 4.0
    last_action: true
    field_sensor: isaa-field
    move_sensor: true
    dead_end_masks: true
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
  shaping: isaa-field
  bc: isaa
  bc_episodes: 40
  dagger_rounds: 4
  eval_freq: 500000
  eval_scenarios: 21
  checkpoint_freq: 500000
  hyperparams:
    pool_size: 64
    pool_refresh: 1
  vec: native
  device: cpu
resolved_hyperparams:
  n_envs: 256
  pool_size: 64
  pool_refresh: 1
  torch_threads: 2
  policy: MlpPolicy
  n_steps: 64
  batch_size: 4096
  n_epochs: 3
  learning_rate: 0.0003
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.01
  policy_kwargs:
    net_arch:
    - 128
    - 128
device_used: cpu
versions:
  stable_baselines3: 2.9.2
  gymnasium: 1.4.0
  torch: 2.13.0+cpu
  numpy: 2.4.6
  uav_env: 0.1.0
