format: hexapod_env/tuned-baseline/1
name: dynamic-model_error_large
env_id: HexapodLeg-v1
env_kwargs:
  gain_range: 8.0
  inertia_error: 0.3
  law: dynamic
  length_error: 0.05
  mass_error: 0.3
  mount: rail
  payload_kg: 10.0
  payload_range:
  - 0.0
  - 2.0
  variant: improved
  control_mode: gains
gain_factors:
  position_kp: 1.0
  position_ki: 1.0
  speed_kp: 1.0
  speed_ki: 1.0
  lambda1: 6.685175897180291
  lambda2: 7.090012234423908
  kv: 4.988222203737606
  k_switch: 0.22756376780674786
  phi: 1.9789644591384443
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
  train_score: -2506.1614619040533
  engine: ray.tune
validation:
  x/mean_mm: 11.557228466808386
  x/max_mm: 27.468336633941007
  y/mean_mm: 0.0014071503214266887
  y/max_mm: 1.524185343926901
  z/mean_mm: 16.337776132573417
  z/max_mm: 31.216168816217362
  phases/homing/x/mean_mm: 11.598407223523123
  phases/homing/x/max_mm: 27.468336633941007
  phases/homing/y/mean_mm: 0.016182189796430786
  phases/homing/y/max_mm: 1.524185343926901
  phases/homing/z/mean_mm: 15.665543302026743
  phases/homing/z/max_mm: 27.70766104300626
  phases/swing/x/mean_mm: 12.149425115093962
  phases/swing/x/max_mm: 26.96940765623332
  phases/swing/y/mean_mm: 8.64443880471555e-09
  phases/swing/y/max_mm: 3.021036365324441e-06
  phases/swing/z/mean_mm: 16.1612026143968
  phases/swing/z/max_mm: 31.216168816217362
  phases/support/x/mean_mm: 11.106217854475085
  phases/support/x/max_mm: 24.792446143636877
  phases/support/y/mean_mm: 2.5165677806339447e-16
  phases/support/y/max_mm: 1.2981785605326778e-13
  phases/support/z/mean_mm: 16.582245076296992
  phases/support/z/max_mm: 29.611617314699636
  error_3d_mean_mm: 21.693634761769612
  switches: 0.0
  energy_J: 76.1703673026839
  return: -2495.529701276532
  steps: 1150.0
  time_dynamic_s: 23.0
  time_kinematic_s: 0.0
  time_dynamic_fraction: 1.0
  time_kinematic_fraction: 0.0
  reward_energy: -0.7617036730268392
  reward_switch: 0.0
  reward_termination: 0.0
  reward_tracking: -2494.7679976035065
  error_3d_max_mm: 36.915128758129924
  return_std: 772.258941724004
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller dynamic --scenario model_error_large
    --trials 40 --grid-trials 40
  commit: 91d9b4afb7d8f904708a72441b1878b16fcc8316
