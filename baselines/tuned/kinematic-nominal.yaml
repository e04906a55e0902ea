format: hexapod_env/tuned-baseline/1
name: kinematic-nominal
env_id: HexapodLeg-v1
env_kwargs:
  gain_range: 8.0
  law: kinematic
  mount: rail
  payload_kg: 10.0
  variant: improved
  control_mode: gains
gain_factors:
  position_kp: 7.903085474767138
  position_ki: 6.267656093832834
  speed_kp: 4.107865424069633
  speed_ki: 7.999199977976763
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
  train_score: -33.97703776402109
  engine: ray.tune
validation:
  x/mean_mm: 0.04853238399236686
  x/max_mm: 0.4771651113481823
  y/mean_mm: 0.016352838270149477
  y/max_mm: 2.680379224183633
  z/mean_mm: 0.2592287303491901
  z/max_mm: 2.3369697464712402
  phases/homing/x/mean_mm: 0.007150240423762039
  phases/homing/x/max_mm: 0.2089497035948143
  phases/homing/y/mean_mm: 0.13652378956967842
  phases/homing/y/max_mm: 2.680379224183633
  phases/homing/z/mean_mm: 0.01287919293072195
  phases/homing/z/max_mm: 0.22947668130157695
  phases/swing/x/mean_mm: 0.01895355583804783
  phases/swing/x/max_mm: 0.2442604966611528
  phases/swing/y/mean_mm: 0.006336234929028366
  phases/swing/y/max_mm: 0.20122775767718562
  phases/swing/z/mean_mm: 0.10855070378814498
  phases/swing/z/max_mm: 0.9683168512091278
  phases/support/x/mean_mm: 0.07761352903620695
  phases/support/x/max_mm: 0.4771651113481823
  phases/support/y/mean_mm: 0.003836798892735493
  phases/support/y/max_mm: 0.09460356661502677
  phases/support/z/mean_mm: 0.4132955065063853
  phases/support/z/max_mm: 2.3369697464712402
  error_3d_mean_mm: 0.283951145827423
  switches: 0.0
  energy_J: 35.67651246598208
  return: -33.01114689481345
  steps: 1150.0
  time_dynamic_s: 0.0
  time_kinematic_s: 23.0
  time_dynamic_fraction: 0.0
  time_kinematic_fraction: 1.0
  reward_energy: -0.35676512465982063
  reward_switch: 0.0
  reward_termination: 0.0
  reward_tracking: -32.65438177015365
  error_3d_max_mm: 2.6845160710937472
  return_std: 1.821474700975125
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller kinematic --scenario nominal
    --trials 40 --grid-trials 40
  commit: 016b11cbb86fc10c37235ee85e544898aac98a58
