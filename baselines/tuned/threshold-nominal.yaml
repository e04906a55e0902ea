format: hexapod_env/tuned-baseline/1
name: threshold-nominal
env_id: HexapodLeg-v1
env_kwargs:
  gain_range: 8.0
  law: threshold
  mount: rail
  payload_kg: 10.0
  variant: improved
  control_mode: gains
gain_factors:
  position_kp: 4.943930092399116
  position_ki: 0.2289058347936377
  speed_kp: 1.9180544021625954
  speed_ki: 0.592994096043641
  lambda1: 2.0443170199225937
  lambda2: 1.1473325370404956
  kv: 0.32602768854319497
  k_switch: 1.0716800350133717
  phi: 4.096159119076283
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
  train_score: -118.39104060301588
  engine: ray.tune
validation:
  x/mean_mm: 0.8398714688987019
  x/max_mm: 8.699374773713824
  y/mean_mm: 0.03659257092378139
  y/max_mm: 2.611314529643924
  z/mean_mm: 0.2853236296714219
  z/max_mm: 2.307225236108934
  phases/homing/x/mean_mm: 0.07194839981457604
  phases/homing/x/max_mm: 0.2724797044429961
  phases/homing/y/mean_mm: 0.11705357773128507
  phases/homing/y/max_mm: 2.611314529643924
  phases/homing/z/mean_mm: 0.16408517826776975
  phases/homing/z/max_mm: 1.0138091192445353
  phases/swing/x/mean_mm: 0.3678409806723234
  phases/swing/x/max_mm: 8.699374773713824
  phases/swing/y/mean_mm: 0.05275809555159031
  phases/swing/y/max_mm: 0.6836964773960562
  phases/swing/z/mean_mm: 0.23166086814149156
  phases/swing/z/max_mm: 2.307225236108934
  phases/support/x/mean_mm: 1.3218815132491732
  phases/support/x/max_mm: 4.307825351519967
  phases/support/y/mean_mm: 0.011058259651674104
  phases/support/y/max_mm: 0.16282268858502608
  phases/support/z/mean_mm: 0.345777109386145
  phases/support/z/max_mm: 0.7212497164705844
  error_3d_mean_mm: 0.9483867240337069
  switches: 50.6
  energy_J: 22.10900673473263
  return: -114.34556333122359
  steps: 1150.0
  time_dynamic_s: 11.895900000000001
  time_kinematic_s: 11.104099999999999
  time_dynamic_fraction: 0.5172130434782609
  time_kinematic_fraction: 0.4827869565217391
  reward_energy: -0.22109006734732634
  reward_switch: -5.06
  reward_termination: 0.0
  reward_tracking: -109.06447326387634
  error_3d_max_mm: 8.866284017189862
  return_std: 8.364600415275353
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller threshold --scenario nominal
    --trials 40 --grid-trials 40
  commit: 016b11cbb86fc10c37235ee85e544898aac98a58
