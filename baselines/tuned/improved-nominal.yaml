format: hexapod_env/tuned-baseline/1
name: improved-nominal
env_id: HexapodLeg-v1
env_kwargs:
  gain_range: 8.0
  mount: rail
  payload_kg: 10.0
  variant: improved
  control_mode: gains
gain_factors:
  position_kp: 0.8492025016779549
  position_ki: 6.286906692452381
  speed_kp: 1.4016154379306425
  speed_ki: 1.7166329426908231
  lambda1: 6.864708909901498
  lambda2: 0.19964915436395855
  kv: 4.044592402204478
  k_switch: 0.5528162310993308
  phi: 6.723281488864967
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
  train_score: -25.70890578114118
  engine: ray.tune
validation:
  x/mean_mm: 0.09237280583148402
  x/max_mm: 0.6207628314880784
  y/mean_mm: 0.06505480513480245
  y/max_mm: 4.601297677932453
  z/mean_mm: 0.06843890490878761
  z/max_mm: 2.154765618310517
  phases/homing/x/mean_mm: 0.11451297418658235
  phases/homing/x/max_mm: 0.6207628314880784
  phases/homing/y/mean_mm: 0.5186434571363159
  phases/homing/y/max_mm: 4.601297677932453
  phases/homing/z/mean_mm: 0.29084554746616315
  phases/homing/z/max_mm: 2.154765618310517
  phases/swing/x/mean_mm: 0.03130465633397633
  phases/swing/x/max_mm: 0.2868591272276455
  phases/swing/y/mean_mm: 0.04922687169499227
  phases/swing/y/max_mm: 0.810798288177812
  phases/swing/z/mean_mm: 0.053917922641297446
  phases/swing/z/max_mm: 0.5049094442834967
  phases/support/x/mean_mm: 0.13448388989543172
  phases/support/x/max_mm: 0.33093572700153284
  phases/support/y/mean_mm: 0.001327646547741198
  phases/support/y/max_mm: 0.009174523494417296
  phases/support/z/mean_mm: 0.042261867849842635
  phases/support/z/max_mm: 0.13275764418407832
  error_3d_mean_mm: 0.18691609867157782
  switches: 7.0
  energy_J: 42.73417999712363
  return: -22.622693147202686
  steps: 1150.0
  time_dynamic_s: 13.8469
  time_kinematic_s: 9.1531
  time_dynamic_fraction: 0.6020391304347827
  time_kinematic_fraction: 0.39796086956521737
  reward_energy: -0.4273417999712363
  reward_switch: -0.7
  reward_termination: 0.0
  reward_tracking: -21.495351347231452
  error_3d_max_mm: 4.61468166820877
  return_std: 5.704996352934889
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller improved --scenario nominal
    --trials 40 --grid-trials 40
  commit: 016b11cbb86fc10c37235ee85e544898aac98a58
