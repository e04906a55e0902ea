format: hexapod_env/tuned-baseline/1
name: improved-actuator_lag
env_id: HexapodLeg-v1
env_kwargs:
  actuator_delay_ticks: 2
  actuator_lag: 0.005
  gain_range: 8.0
  mount: rail
  payload_kg: 10.0
  variant: improved
  control_mode: gains
gain_factors:
  position_kp: 1.2296926548621971
  position_ki: 1.1640692306461708
  speed_kp: 0.719502620093975
  speed_ki: 0.688635054839432
  lambda1: 0.3759693248238755
  lambda2: 1.1724427153533488
  kv: 1.7295908286204023
  k_switch: 0.26485499220651926
  phi: 6.788601458914024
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
  train_score: -384.0876857206101
  engine: ray.tune
validation:
  x/mean_mm: 1.650817513674145
  x/max_mm: 23.552417423380295
  y/mean_mm: 0.177640460915373
  y/max_mm: 6.010571210557507
  z/mean_mm: 2.5458660202788344
  z/max_mm: 55.93777058843319
  phases/homing/x/mean_mm: 0.27946459862539763
  phases/homing/x/max_mm: 1.812272030365731
  phases/homing/y/mean_mm: 0.7822581796947408
  phases/homing/y/max_mm: 6.010571210557507
  phases/homing/z/mean_mm: 1.1909967682409428
  phases/homing/z/max_mm: 4.95801423576514
  phases/swing/x/mean_mm: 0.6029942407306026
  phases/swing/x/max_mm: 14.199447147321381
  phases/swing/y/mean_mm: 0.21057964256357212
  phases/swing/y/max_mm: 3.6312348853662457
  phases/swing/z/mean_mm: 1.4325054869201348
  phases/swing/z/max_mm: 55.93777058843319
  phases/support/x/mean_mm: 2.665243787556593
  phases/support/x/max_mm: 23.552417423380295
  phases/support/y/mean_mm: 0.05216645488266243
  phases/support/y/max_mm: 1.189140181285313
  phases/support/z/mean_mm: 3.6066979623041737
  phases/support/z/max_mm: 52.89363654713419
  error_3d_mean_mm: 3.5020734900360844
  switches: 34.9
  energy_J: 172.37141979539643
  return: -407.95216555210357
  steps: 1150.0
  time_dynamic_s: 12.0748
  time_kinematic_s: 10.9252
  time_dynamic_fraction: 0.5249913043478261
  time_kinematic_fraction: 0.47500869565217396
  reward_energy: -1.7237141979539643
  reward_switch: -3.490000000000002
  reward_termination: 0.0
  reward_tracking: -402.73845135414996
  error_3d_max_mm: 56.24967074672388
  return_std: 96.0839909178961
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller improved --scenario actuator_lag
    --trials 40 --grid-trials 40
  commit: 016b11cbb86fc10c37235ee85e544898aac98a58
