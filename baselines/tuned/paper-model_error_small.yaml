format: hexapod_env/tuned-baseline/1
name: paper-model_error_small
env_id: HexapodLeg-v1
env_kwargs:
  gain_range: 8.0
  inertia_error: 0.1
  length_error: 0.01
  mass_error: 0.1
  mount: rail
  payload_kg: 10.0
  variant: paper
  control_mode: gains
gain_factors:
  position_kp: 7.124925729040741
  position_ki: 1.519080897580372
  speed_kp: 0.7679315539514355
  speed_ki: 0.22673829357269015
  lambda1: 4.923291274399909
  lambda2: 1.766424411539177
  kv: 1.6965516910912317
  k_switch: 0.2831427985636099
  phi: 5.025553511109654
search:
  sampler: tpe
  sampler_seed: 0
  trials: 40
  train_seeds:
  - 30000
  - 30001
  - 30002
  validation_seeds:
  - 31000
  - 31001
  - 31002
  - 31003
  - 31004
  - 31005
  - 31006
  - 31007
  - 31008
  - 31009
  objective:
    metric: return
    mode: max
  train_score: -578.1008415809367
  engine: ray.tune
validation:
  x/mean_mm: 2.7815620055178103
  x/max_mm: 15.795266833527306
  y/mean_mm: 0.015880225641033523
  y/max_mm: 0.6837991364939568
  z/mean_mm: 3.5570805299646304
  z/max_mm: 15.868851055739874
  phases/homing/x/mean_mm: 2.456070765449873
  phases/homing/x/max_mm: 7.868206104050106
  phases/homing/y/mean_mm: 0.17329783480626954
  phases/homing/y/max_mm: 0.6837991364939568
  phases/homing/z/mean_mm: 3.003181276361655
  phases/homing/z/max_mm: 14.443183980372476
  phases/swing/x/mean_mm: 2.941165348833214
  phases/swing/x/max_mm: 15.795266833527306
  phases/swing/y/mean_mm: 0.0020571949498769293
  phases/swing/y/max_mm: 0.18461089882568005
  phases/swing/z/mean_mm: 4.099630788844604
  phases/swing/z/max_mm: 15.868851055739874
  phases/support/x/mean_mm: 2.716108038042581
  phases/support/x/max_mm: 14.44296823305069
  phases/support/y/mean_mm: 1.1230465194957558e-05
  phases/support/y/max_mm: 0.015606046556015562
  phases/support/z/mean_mm: 3.2424843780718127
  phases/support/z/max_mm: 8.363889643185463
  error_3d_mean_mm: 4.984426831581802
  switches: 10.2
  energy_J: 44.72211490069862
  return: -574.676306780914
  steps: 1150.0
  time_dynamic_s: 12.2881
  time_kinematic_s: 10.711900000000002
  time_dynamic_fraction: 0.5342652173913043
  time_kinematic_fraction: 0.46573478260869566
  reward_energy: -0.4472211490069863
  reward_switch: -1.02
  reward_termination: 0.0
  reward_tracking: -573.2090856319076
  error_3d_max_mm: 17.426584999521502
  return_std: 116.5591207952127
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller paper --scenario model_error_small
    --trials 40 --grid-trials 40
  commit: 016b11cbb86fc10c37235ee85e544898aac98a58
