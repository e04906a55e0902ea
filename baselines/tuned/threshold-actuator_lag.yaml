format: hexapod_env/tuned-baseline/1
name: threshold-actuator_lag
env_id: HexapodLeg-v1
env_kwargs:
  actuator_delay_ticks: 2
  actuator_lag: 0.005
  gain_range: 8.0
  law: threshold
  mount: rail
  payload_kg: 10.0
  variant: improved
  control_mode: gains
gain_factors:
  position_kp: 1.2250842972648472
  position_ki: 2.447207100978559
  speed_kp: 1.533236508700264
  speed_ki: 1.205222154454109
  lambda1: 0.7279588453288187
  lambda2: 1.8344717378767283
  kv: 0.7713851444779679
  k_switch: 5.100497609545198
  phi: 6.877940154930255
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
  train_score: -431.1179695860419
  engine: ray.tune
validation:
  x/mean_mm: 2.028343869902982
  x/max_mm: 40.81790348801838
  y/mean_mm: 0.0857758167882175
  y/max_mm: 4.582703510069004
  z/mean_mm: 3.9211532565244576
  z/max_mm: 166.82847083624063
  phases/homing/x/mean_mm: 0.12012756365547098
  phases/homing/x/max_mm: 0.6627873040581378
  phases/homing/y/mean_mm: 0.6899485124324279
  phases/homing/y/max_mm: 4.582703510069004
  phases/homing/z/mean_mm: 0.46580535659167116
  phases/homing/z/max_mm: 2.2466648848473714
  phases/swing/x/mean_mm: 0.6728905166261067
  phases/swing/x/max_mm: 29.728980446283263
  phases/swing/y/mean_mm: 0.04850906513297319
  phases/swing/y/max_mm: 1.7729711047238386
  phases/swing/z/mean_mm: 2.2742810411244276
  phases/swing/z/max_mm: 86.1953483487643
  phases/support/x/mean_mm: 3.36296993590189
  phases/support/x/max_mm: 40.81790348801838
  phases/support/y/mean_mm: 0.013030431255615626
  phases/support/y/max_mm: 0.3915200477650469
  phases/support/z/mean_mm: 5.732198734729944
  phases/support/z/max_mm: 166.82847083624063
  error_3d_mean_mm: 4.872773209477516
  switches: 152.7
  energy_J: 365.4397685244333
  return: -579.2933167751584
  steps: 1150.0
  time_dynamic_s: 7.613300000000001
  time_kinematic_s: 15.3867
  time_dynamic_fraction: 0.3310130434782609
  time_kinematic_fraction: 0.6689869565217391
  reward_energy: -3.6543976852443327
  reward_switch: -15.269999999999968
  reward_termination: 0.0
  reward_tracking: -560.368919089914
  error_3d_max_mm: 169.44252840090604
  return_std: 198.73031702362616
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller threshold --scenario actuator_lag
    --trials 40 --grid-trials 40
  commit: 016b11cbb86fc10c37235ee85e544898aac98a58
