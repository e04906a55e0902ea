format: hexapod_env/tuned-baseline/1
name: dynamic-sensor_noise
env_id: HexapodLeg-v1
env_kwargs:
  encoder_resolution: 0.001
  force_noise_std: 0.5
  gain_range: 8.0
  law: dynamic
  mount: rail
  payload_kg: 10.0
  proximity_noise_std: 0.001
  sensor_latency_ticks: 2
  variant: improved
  control_mode: gains
gain_factors:
  position_kp: 1.0
  position_ki: 1.0
  speed_kp: 1.0
  speed_ki: 1.0
  lambda1: 0.368267682992354
  lambda2: 7.514162309760559
  kv: 0.7638103398825554
  k_switch: 3.93829880732395
  phi: 0.4006029111865262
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
  train_score: -45.6989492743239
  engine: ray.tune
validation:
  x/mean_mm: 0.2697364260211421
  x/max_mm: 2.3053170228677367
  y/mean_mm: 0.037492327225578145
  y/max_mm: 1.8564492906721362
  z/mean_mm: 0.19624363276587364
  z/max_mm: 4.236672971217104
  phases/homing/x/mean_mm: 0.2358943459434668
  phases/homing/x/max_mm: 1.2261579756717433
  phases/homing/y/mean_mm: 0.1427366277716719
  phases/homing/y/max_mm: 1.8564492906721362
  phases/homing/z/mean_mm: 0.16205745335508134
  phases/homing/z/max_mm: 0.4313818468844044
  phases/swing/x/mean_mm: 0.2521036726610982
  phases/swing/x/max_mm: 2.261103122127045
  phases/swing/y/mean_mm: 0.025430319097721553
  phases/swing/y/max_mm: 0.07628596146674156
  phases/swing/z/mean_mm: 0.15497209717003466
  phases/swing/z/max_mm: 0.5697065999574757
  phases/support/x/mean_mm: 0.28860133772078755
  phases/support/x/max_mm: 2.3053170228677367
  phases/support/y/mean_mm: 0.0289981165637883
  phases/support/y/max_mm: 0.07873105407852383
  phases/support/z/mean_mm: 0.23289498103121833
  phases/support/z/max_mm: 4.236672971217104
  error_3d_mean_mm: 0.37664939351830296
  switches: 0.0
  energy_J: 95.8303331651712
  return: -44.27298358625656
  steps: 1150.0
  time_dynamic_s: 23.0
  time_kinematic_s: 0.0
  time_dynamic_fraction: 1.0
  time_kinematic_fraction: 0.0
  reward_energy: -0.958303331651712
  reward_switch: 0.0
  reward_termination: 0.0
  reward_tracking: -43.31468025460487
  error_3d_max_mm: 4.281024240153021
  return_std: 2.400136006293169
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller dynamic --scenario sensor_noise
    --trials 40 --grid-trials 40
  commit: 016b11cbb86fc10c37235ee85e544898aac98a58
