format: hexapod_env/tuned-baseline/1
name: kinematic-friction
env_id: HexapodLeg-v1
env_kwargs:
  gain_range: 8.0
  joint_damping:
  - 0.5
  - 2.0
  joint_friction:
  - 1.0
  - 3.0
  law: kinematic
  mount: rail
  payload_kg: 10.0
  variant: improved
  control_mode: gains
gain_factors:
  position_kp: 7.292105141070388
  position_ki: 3.8003974531333884
  speed_kp: 6.8541403370853
  speed_ki: 7.267677896177536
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
  train_score: -38.757722396382974
  engine: ray.tune
validation:
  x/mean_mm: 0.06040068443690444
  x/max_mm: 0.5737148808898918
  y/mean_mm: 0.02335988105572318
  y/max_mm: 2.339897888334223
  z/mean_mm: 0.2956340453899906
  z/max_mm: 2.870433118385307
  phases/homing/x/mean_mm: 0.010116188121923022
  phases/homing/x/max_mm: 0.16908757543599578
  phases/homing/y/mean_mm: 0.12425562917583725
  phases/homing/y/max_mm: 2.339897888334223
  phases/homing/z/mean_mm: 0.015294430880314935
  phases/homing/z/max_mm: 0.15552910052463176
  phases/swing/x/mean_mm: 0.019959375990879377
  phases/swing/x/max_mm: 0.23282276193692386
  phases/swing/y/mean_mm: 0.009931371447723037
  phases/swing/y/max_mm: 0.36742107767032517
  phases/swing/z/mean_mm: 0.13783992303355697
  phases/swing/z/max_mm: 1.395178408183817
  phases/support/x/mean_mm: 0.09911241515725347
  phases/support/x/max_mm: 0.5737148808898918
  phases/support/y/mean_mm: 0.016615305241704268
  phases/support/y/max_mm: 0.30488945159060993
  phases/support/z/mean_mm: 0.4607029062422619
  phases/support/z/max_mm: 2.870433118385307
  error_3d_mean_mm: 0.32406564822157385
  switches: 0.0
  energy_J: 35.49226353047441
  return: -37.622472180785735
  steps: 1150.0
  time_dynamic_s: 0.0
  time_kinematic_s: 23.0
  time_dynamic_fraction: 0.0
  time_kinematic_fraction: 1.0
  reward_energy: -0.35492263530474405
  reward_switch: 0.0
  reward_termination: 0.0
  reward_tracking: -37.26754954548098
  error_3d_max_mm: 2.8789296481051654
  return_std: 1.841365698827958
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller kinematic --scenario friction
    --trials 40 --grid-trials 40
  commit: 91d9b4afb7d8f904708a72441b1878b16fcc8316
