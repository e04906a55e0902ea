format: hexapod_env/tuned-baseline/1
name: improved-rough
env_id: HexapodLeg-v1
env_kwargs:
  gain_range: 8.0
  mount: rail
  payload_kg: 10.0
  terrain: rough
  variant: improved
  control_mode: gains
gain_factors:
  position_kp: 2.1025204993966153
  position_ki: 3.396303557699868
  speed_kp: 0.4216659502142433
  speed_ki: 0.5366397467233064
  lambda1: 6.9001533941857405
  lambda2: 1.3906384334946855
  kv: 1.9929331291611676
  k_switch: 0.24840675410352245
  phi: 2.8524105123544388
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
  train_score: -74.0980299415171
  engine: ray.tune
validation:
  x/mean_mm: 0.28831921556054513
  x/max_mm: 6.202306966532623
  y/mean_mm: 0.13622504892720805
  y/max_mm: 11.845029058247052
  z/mean_mm: 0.3342823895788053
  z/max_mm: 9.352594613028176
  phases/homing/x/mean_mm: 0.5902773002538776
  phases/homing/x/max_mm: 6.202306966532623
  phases/homing/y/mean_mm: 0.6691735339250732
  phases/homing/y/max_mm: 11.845029058247052
  phases/homing/z/mean_mm: 1.5489745765720673
  phases/homing/z/max_mm: 6.860052938744254
  phases/swing/x/mean_mm: 0.18705318045680147
  phases/swing/x/max_mm: 4.273276164014794
  phases/swing/y/mean_mm: 0.16656786387374928
  phases/swing/y/max_mm: 6.649683380639703
  phases/swing/z/mean_mm: 0.2976014822775679
  phases/swing/z/max_mm: 9.352594613028176
  phases/support/x/mean_mm: 0.3139423944394642
  phases/support/x/max_mm: 2.9962722078712147
  phases/support/y/mean_mm: 0.024643190217657922
  phases/support/y/max_mm: 0.4185040953944233
  phases/support/z/mean_mm: 0.159344372222523
  phases/support/z/max_mm: 1.308530940123287
  error_3d_mean_mm: 0.5782508578957499
  switches: 8.6
  energy_J: 59.8966940084263
  return: -67.95781559809551
  steps: 1150.0
  time_dynamic_s: 13.5625
  time_kinematic_s: 9.4375
  time_dynamic_fraction: 0.5896739130434783
  time_kinematic_fraction: 0.4103260869565218
  reward_energy: -0.598966940084263
  reward_switch: -0.86
  reward_termination: 0.0
  reward_tracking: -66.49884865801127
  error_3d_max_mm: 11.954556421463579
  return_std: 29.384834300952193
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller improved --scenario rough --trials
    40 --grid-trials 40
  commit: 91d9b4afb7d8f904708a72441b1878b16fcc8316
