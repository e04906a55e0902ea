format: hexapod_env/tuned-baseline/1
name: kinematic-sensor_noise
env_id: HexapodLeg-v1
env_kwargs:
  encoder_resolution: 0.001
  force_noise_std: 0.5
  gain_range: 8.0
  law: kinematic
  mount: rail
  payload_kg: 10.0
  proximity_noise_std: 0.001
  sensor_latency_ticks: 2
  variant: improved
  control_mode: gains
gain_factors:
  position_kp: 7.688694124945879
  position_ki: 0.2474661188952946
  speed_kp: 1.6430636217854555
  speed_ki: 7.370514234141118
  lambda1: 1.0
  lambda2: 1.0
  kv: 1.0
  k_switch: 1.0
  phi: 1.0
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
  train_score: -65.60694740151025
  engine: ray.tune
validation:
  x/mean_mm: 0.29281857210596296
  x/max_mm: 1.3390391574749083
  y/mean_mm: 0.10042542663944629
  y/max_mm: 5.148908359463651
  z/mean_mm: 0.3281239941528663
  z/max_mm: 3.8044459844197576
  phases/homing/x/mean_mm: 0.29152644016556023
  phases/homing/x/max_mm: 1.3390391574749083
  phases/homing/y/mean_mm: 0.43799173479328407
  phases/homing/y/max_mm: 5.148908359463651
  phases/homing/z/mean_mm: 0.14964924094156803
  phases/homing/z/max_mm: 0.6735421469440395
  phases/swing/x/mean_mm: 0.23147481255101918
  phases/swing/x/max_mm: 0.9144289471543221
  phases/swing/y/mean_mm: 0.06105463509947469
  phases/swing/y/max_mm: 0.37381688083237824
  phases/swing/z/mean_mm: 0.2005800193929832
  phases/swing/z/max_mm: 1.662844269510133
  phases/support/x/mean_mm: 0.33904174709557133
  phases/support/x/max_mm: 0.9822384162779529
  phases/support/y/mean_mm: 0.07369246893545199
  phases/support/y/max_mm: 0.3526308352709902
  phases/support/z/mean_mm: 0.45352776742466167
  phases/support/z/max_mm: 3.8044459844197576
  error_3d_mean_mm: 0.5470609874505323
  switches: 0.0
  energy_J: 37.655521936252576
  return: -63.28856877617377
  steps: 1150.0
  time_dynamic_s: 0.0
  time_kinematic_s: 23.0
  time_dynamic_fraction: 0.0
  time_kinematic_fraction: 1.0
  reward_energy: -0.37655521936252584
  reward_switch: 0.0
  reward_termination: 0.0
  reward_tracking: -62.912013556811246
  error_3d_max_mm: 5.168965495625012
  return_std: 5.73008120046341
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller kinematic --scenario sensor_noise
    --trials 40 --grid-trials 40
  commit: 016b11cbb86fc10c37235ee85e544898aac98a58
