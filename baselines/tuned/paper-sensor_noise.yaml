format: hexapod_env/tuned-baseline/1
name: paper-sensor_noise
env_id: HexapodLeg-v1
env_kwargs:
  encoder_resolution: 0.001
  force_noise_std: 0.5
  gain_range: 8.0
  mount: rail
  payload_kg: 10.0
  proximity_noise_std: 0.001
  sensor_latency_ticks: 2
  variant: paper
  control_mode: gains
gain_factors:
  position_kp: 7.16547945691461
  position_ki: 0.9465847141278907
  speed_kp: 1.4357846538130852
  speed_ki: 0.12773113987277046
  lambda1: 6.028866031851449
  lambda2: 1.385765473424476
  kv: 3.890122089819147
  k_switch: 0.34808560184854787
  phi: 2.936034704955915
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
  train_score: -263.9648949646227
  engine: ray.tune
validation:
  x/mean_mm: 0.8255846167947869
  x/max_mm: 5.588641855185234
  y/mean_mm: 0.031127147608656543
  y/max_mm: 0.6975460498031015
  z/mean_mm: 1.8106111429009957
  z/max_mm: 8.179666094429106
  phases/homing/x/mean_mm: 0.552944153674394
  phases/homing/x/max_mm: 2.958036053393842
  phases/homing/y/mean_mm: 0.18521176408154708
  phases/homing/y/max_mm: 0.6975460498031015
  phases/homing/z/mean_mm: 2.2666021932343847
  phases/homing/z/max_mm: 7.122562823148604
  phases/swing/x/mean_mm: 0.9284399448032179
  phases/swing/x/max_mm: 5.588641855185234
  phases/swing/y/mean_mm: 0.01469110536558243
  phases/swing/y/max_mm: 0.1708000674311357
  phases/swing/z/mean_mm: 3.151558798029536
  phases/swing/z/max_mm: 8.179666094429106
  phases/support/x/mean_mm: 0.7938831979751957
  phases/support/x/max_mm: 5.5297260041237415
  phases/support/y/mean_mm: 0.017773409878813696
  phases/support/y/max_mm: 0.06958526408902767
  phases/support/z/mean_mm: 0.7289018931656928
  phases/support/z/max_mm: 6.011859865073799
  error_3d_mean_mm: 2.143321949661851
  switches: 20.2
  energy_J: 1078.605285213609
  return: -259.288077063249
  steps: 1150.0
  time_dynamic_s: 11.965399999999999
  time_kinematic_s: 11.034600000000001
  time_dynamic_fraction: 0.5202347826086956
  time_kinematic_fraction: 0.47976521739130434
  reward_energy: -10.786052852136097
  reward_switch: -2.0200000000000005
  reward_termination: 0.0
  reward_tracking: -246.4820242111128
  error_3d_max_mm: 8.18022082799471
  return_std: 4.510768059717109
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller paper --scenario sensor_noise
    --trials 40 --grid-trials 40
  commit: 016b11cbb86fc10c37235ee85e544898aac98a58
