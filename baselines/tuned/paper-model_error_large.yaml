format: hexapod_env/tuned-baseline/1
name: paper-model_error_large
env_id: HexapodLeg-v1
env_kwargs:
  gain_range: 8.0
  inertia_error: 0.3
  length_error: 0.05
  mass_error: 0.3
  mount: rail
  payload_kg: 10.0
  payload_range:
  - 0.0
  - 2.0
  variant: paper
  control_mode: gains
gain_factors:
  position_kp: 2.3800284896645327
  position_ki: 4.587659212677652
  speed_kp: 1.003030267622677
  speed_ki: 0.14529740322272502
  lambda1: 7.900247868833584
  lambda2: 0.9015969917524376
  kv: 4.516213883365554
  k_switch: 0.29082152543819695
  phi: 1.0266475404018907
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
  train_score: -2457.138977844305
  engine: ray.tune
validation:
  x/mean_mm: 11.698677807469414
  x/max_mm: 30.22809867692923
  y/mean_mm: 0.027901797184398575
  y/max_mm: 0.8282721416917683
  z/mean_mm: 15.968544752880101
  z/max_mm: 46.642016933649
  phases/homing/x/mean_mm: 11.000026272876415
  phases/homing/x/max_mm: 29.28447033262312
  phases/homing/y/mean_mm: 0.27619289323390006
  phases/homing/y/max_mm: 0.8282721416917683
  phases/homing/z/mean_mm: 9.695700181944506
  phases/homing/z/max_mm: 38.373696156948526
  phases/swing/x/mean_mm: 12.661016211997906
  phases/swing/x/max_mm: 27.565750756340325
  phases/swing/y/mean_mm: 0.009293959583369128
  phases/swing/y/max_mm: 0.44097092339144106
  phases/swing/z/mean_mm: 16.777034269526446
  phases/swing/z/max_mm: 46.642016933649
  phases/support/x/mean_mm: 11.093365926505212
  phases/support/x/max_mm: 30.22809867692923
  phases/support/y/mean_mm: 0.00047582604358707974
  phases/support/y/max_mm: 0.14533161710491838
  phases/support/z/mean_mm: 16.407651710551278
  phases/support/z/max_mm: 30.510416730699987
  error_3d_mean_mm: 21.64300671129817
  switches: 13.4
  energy_J: 72.52491340130086
  return: -2491.0110209333025
  steps: 1150.0
  time_dynamic_s: 12.4368
  time_kinematic_s: 10.5632
  time_dynamic_fraction: 0.5407304347826087
  time_kinematic_fraction: 0.4592695652173913
  reward_energy: -0.7252491340130087
  reward_switch: -1.3400000000000003
  reward_termination: 0.0
  reward_tracking: -2488.945771799289
  error_3d_max_mm: 49.16659802506564
  return_std: 725.173834832219
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller paper --scenario model_error_large
    --trials 40 --grid-trials 40
  commit: 91d9b4afb7d8f904708a72441b1878b16fcc8316
