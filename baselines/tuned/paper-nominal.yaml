format: hexapod_env/tuned-baseline/1
name: paper-nominal
env_id: HexapodLeg-v1
env_kwargs:
  gain_range: 8.0
  mount: rail
  payload_kg: 10.0
  variant: paper
  control_mode: gains
gain_factors:
  position_kp: 7.976254880797487
  position_ki: 0.6032748484475102
  speed_kp: 3.1452971175674955
  speed_ki: 0.3530199586902846
  lambda1: 5.25921681774443
  lambda2: 0.5677707013076692
  kv: 7.938954220177752
  k_switch: 0.42726662987322434
  phi: 2.7943305548431874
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
  train_score: -189.4686217934977
  engine: ray.tune
validation:
  x/mean_mm: 0.5629075941508576
  x/max_mm: 1.9598673696045792
  y/mean_mm: 0.010581427482177512
  y/max_mm: 0.6338378386495842
  z/mean_mm: 1.202521829313326
  z/max_mm: 6.2286605287735775
  phases/homing/x/mean_mm: 0.35796519202697635
  phases/homing/x/max_mm: 1.9598673696045792
  phases/homing/y/mean_mm: 0.12161493019124132
  phases/homing/y/max_mm: 0.6338378386495842
  phases/homing/z/mean_mm: 2.1473847020042744
  phases/homing/z/max_mm: 6.2286605287735775
  phases/swing/x/mean_mm: 0.5835114992398738
  phases/swing/x/max_mm: 1.342193463679126
  phases/swing/y/mean_mm: 1.5885463375029907e-05
  phases/swing/y/max_mm: 0.013376348321169096
  phases/swing/z/mean_mm: 2.173851700277243
  phases/swing/z/max_mm: 4.686087045929321
  phases/support/x/mean_mm: 0.5816117323547421
  phases/support/x/max_mm: 1.3285639011428596
  phases/support/y/mean_mm: 2.1143540488938687e-10
  phases/support/y/max_mm: 3.0080760463963765e-08
  phases/support/z/mean_mm: 0.31654728064189713
  phases/support/z/max_mm: 1.0061170879298587
  error_3d_mean_mm: 1.4463232152894048
  switches: 19.0
  energy_J: 2100.4237371270474
  return: -189.23140712955185
  steps: 1150.0
  time_dynamic_s: 12.216000000000003
  time_kinematic_s: 10.784000000000002
  time_dynamic_fraction: 0.5311304347826088
  time_kinematic_fraction: 0.4688695652173912
  reward_energy: -21.004237371270463
  reward_switch: -1.9
  reward_termination: 0.0
  reward_tracking: -166.3271697582815
  error_3d_max_mm: 6.272625676624534
  return_std: 0.6470759834971825
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller paper --scenario nominal --trials
    40 --grid-trials 40
  commit: 016b11cbb86fc10c37235ee85e544898aac98a58
