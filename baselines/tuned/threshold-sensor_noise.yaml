format: hexapod_env/tuned-baseline/1
name: threshold-sensor_noise
env_id: HexapodLeg-v1
env_kwargs:
  encoder_resolution: 0.001
  force_noise_std: 0.5
  gain_range: 8.0
  law: threshold
  mount: rail
  payload_kg: 10.0
  proximity_noise_std: 0.001
  sensor_latency_ticks: 2
  variant: improved
  control_mode: gains
gain_factors:
  position_kp: 2.254132357865468
  position_ki: 6.7057214165046215
  speed_kp: 0.8402981697640551
  speed_ki: 0.38899721108297114
  lambda1: 0.1908416876603315
  lambda2: 7.667393006378735
  kv: 0.8849428860327421
  k_switch: 1.264422462358251
  phi: 4.966673488495764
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
  train_score: -146.47245550676266
  engine: ray.tune
validation:
  x/mean_mm: 0.5434825055608277
  x/max_mm: 14.474426139890417
  y/mean_mm: 0.4568389040101807
  y/max_mm: 5.935267186080623
  z/mean_mm: 0.5414771174040126
  z/max_mm: 7.197258157010111
  phases/homing/x/mean_mm: 0.3696763637066126
  phases/homing/x/max_mm: 3.518812232178148
  phases/homing/y/mean_mm: 1.1897190174234076
  phases/homing/y/max_mm: 5.9108681947761
  phases/homing/z/mean_mm: 1.1515029610043221
  phases/homing/z/max_mm: 3.900510295894777
  phases/swing/x/mean_mm: 0.41754694718309704
  phases/swing/x/max_mm: 14.474426139890417
  phases/swing/y/mean_mm: 0.5409339943768903
  phases/swing/y/max_mm: 5.935267186080623
  phases/swing/z/mean_mm: 0.45932099675942856
  phases/swing/z/max_mm: 6.643828559182996
  phases/support/x/mean_mm: 0.6669018646531615
  phases/support/x/max_mm: 8.868005258617119
  phases/support/y/mean_mm: 0.2716209006662774
  phases/support/y/max_mm: 3.3441419294393904
  phases/support/z/mean_mm: 0.5014232339540657
  phases/support/z/max_mm: 7.197258157010111
  error_3d_mean_mm: 1.184052921297395
  switches: 104.5
  energy_J: 70.425544273442
  return: -147.32034139193487
  steps: 1150.0
  time_dynamic_s: 11.5149
  time_kinematic_s: 11.4851
  time_dynamic_fraction: 0.5006478260869566
  time_kinematic_fraction: 0.49935217391304354
  reward_energy: -0.70425544273442
  reward_switch: -10.45
  reward_termination: 0.0
  reward_tracking: -136.16608594920038
  error_3d_max_mm: 15.10695841725328
  return_std: 39.213743857775995
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller threshold --scenario sensor_noise
    --trials 40 --grid-trials 40
  commit: 016b11cbb86fc10c37235ee85e544898aac98a58
