format: hexapod_env/tuned-baseline/1
name: dynamic-nominal
env_id: HexapodLeg-v1
env_kwargs:
  gain_range: 8.0
  law: dynamic
  mount: rail
  payload_kg: 10.0
  variant: improved
  control_mode: gains
gain_factors:
  position_kp: 1.0
  position_ki: 1.0
  speed_kp: 1.0
  speed_ki: 1.0
  lambda1: 7.18885948289736
  lambda2: 5.966993938366038
  kv: 2.5967721803884727
  k_switch: 4.048103021686589
  phi: 0.38010868786724367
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
  train_score: -3.841776027576176
  engine: ray.tune
validation:
  x/mean_mm: 0.019982687651710768
  x/max_mm: 0.44797099949973546
  y/mean_mm: 0.000790643803606181
  y/max_mm: 0.128502392387724
  z/mean_mm: 0.016092751505543772
  z/max_mm: 0.11418278681007976
  phases/homing/x/mean_mm: 0.003258360315981177
  phases/homing/x/max_mm: 0.44797099949973546
  phases/homing/y/mean_mm: 0.00908222937520602
  phases/homing/y/max_mm: 0.128502392387724
  phases/homing/z/mean_mm: 0.0009966277194828066
  phases/homing/z/max_mm: 0.11418278681007976
  phases/swing/x/mean_mm: 0.013308647446525823
  phases/swing/x/max_mm: 0.21663046107731065
  phases/swing/y/mean_mm: 2.260964240600649e-06
  phases/swing/y/max_mm: 0.00026407331981133587
  phases/swing/z/mean_mm: 0.001680956071363816
  phases/swing/z/max_mm: 0.021182709561529123
  phases/support/x/mean_mm: 0.027775605694887746
  phases/support/x/max_mm: 0.085818650541164
  phases/support/y/mean_mm: 4.530393196186154e-12
  phases/support/y/max_mm: 6.868062485588383e-10
  phases/support/z/mean_mm: 0.029417618712188908
  phases/support/z/max_mm: 0.07591269038309534
  error_3d_mean_mm: 0.02899776435794844
  switches: 0.0
  energy_J: 44.30539745248077
  return: -3.777796875688879
  steps: 1150.0
  time_dynamic_s: 23.0
  time_kinematic_s: 0.0
  time_dynamic_fraction: 1.0
  time_kinematic_fraction: 0.0
  reward_energy: -0.44305397452480755
  reward_switch: 0.0
  reward_termination: 0.0
  reward_tracking: -3.334742901164071
  error_3d_max_mm: 0.47025636798845705
  return_std: 0.1293964407535435
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller dynamic --scenario nominal
    --trials 40 --grid-trials 40
  commit: 016b11cbb86fc10c37235ee85e544898aac98a58
