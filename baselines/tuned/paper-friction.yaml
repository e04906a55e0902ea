format: hexapod_env/tuned-baseline/1
name: paper-friction
env_id: HexapodLeg-v1
env_kwargs:
  gain_range: 8.0
  joint_damping:
  - 0.5
  - 2.0
  joint_friction:
  - 1.0
  - 3.0
  mount: rail
  payload_kg: 10.0
  variant: paper
  control_mode: gains
gain_factors:
  position_kp: 7.3587202381473755
  position_ki: 0.27030527668264437
  speed_kp: 1.7971558405956647
  speed_ki: 0.12914256514770536
  lambda1: 6.749220148730228
  lambda2: 1.1315193633426228
  kv: 4.613989124239547
  k_switch: 0.16373907112774508
  phi: 4.809296351590135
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
  train_score: -227.9616613106488
  engine: ray.tune
validation:
  x/mean_mm: 0.8168691109071252
  x/max_mm: 3.0482270119353654
  y/mean_mm: 0.014244258925069258
  y/max_mm: 0.6992483142382974
  z/mean_mm: 1.5812038497500336
  z/max_mm: 8.364218356379238
  phases/homing/x/mean_mm: 0.7241687651584903
  phases/homing/x/max_mm: 3.0482270119353654
  phases/homing/y/mean_mm: 0.16349843417508098
  phases/homing/y/max_mm: 0.6992483142382974
  phases/homing/z/mean_mm: 2.7190787686971647
  phases/homing/z/max_mm: 8.364218356379238
  phases/swing/x/mean_mm: 0.739825795703978
  phases/swing/x/max_mm: 2.9399344056498524
  phases/swing/y/mean_mm: 6.900933778849683e-05
  phases/swing/y/max_mm: 0.09715547792896631
  phases/swing/z/mean_mm: 2.806123248861417
  phases/swing/z/max_mm: 7.374060161586593
  phases/support/x/mean_mm: 0.8901016549342582
  phases/support/x/max_mm: 2.034923178936859
  phases/support/y/mean_mm: 2.40527881889342e-10
  phases/support/y/max_mm: 5.374723967836782e-08
  phases/support/z/mean_mm: 0.4728684805919744
  phases/support/z/max_mm: 1.1850388538117151
  error_3d_mean_mm: 1.943825594584456
  switches: 19.0
  energy_J: 40.04355780867254
  return: -225.84037895529914
  steps: 1150.0
  time_dynamic_s: 12.2244
  time_kinematic_s: 10.7756
  time_dynamic_fraction: 0.531495652173913
  time_kinematic_fraction: 0.46850434782608696
  reward_energy: -0.40043557808672536
  reward_switch: -1.9
  reward_termination: 0.0
  reward_tracking: -223.5399433772124
  error_3d_max_mm: 8.437725060126432
  return_std: 3.2729482945497654
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller paper --scenario friction --trials
    40 --grid-trials 40
  commit: 91d9b4afb7d8f904708a72441b1878b16fcc8316
