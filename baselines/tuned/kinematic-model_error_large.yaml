format: hexapod_env/tuned-baseline/1
name: kinematic-model_error_large
env_id: HexapodLeg-v1
env_kwargs:
  gain_range: 8.0
  inertia_error: 0.3
  law: kinematic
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
  position_kp: 4.510885967824702
  position_ki: 0.16290298124776637
  speed_kp: 5.215580371027481
  speed_ki: 0.1432693423536325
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
  train_score: -2432.406960752597
  engine: ray.tune
validation:
  x/mean_mm: 11.640948260925558
  x/max_mm: 36.30559561766658
  y/mean_mm: 0.07600999706132387
  y/max_mm: 2.800007338689809
  z/mean_mm: 16.22629122011375
  z/max_mm: 52.70283451455793
  phases/homing/x/mean_mm: 11.27656455508439
  phases/homing/x/max_mm: 25.815160027933672
  phases/homing/y/mean_mm: 0.17078873529376964
  phases/homing/y/max_mm: 2.800007338689809
  phases/homing/z/mean_mm: 11.415046880644706
  phases/homing/z/max_mm: 27.54006710755519
  phases/swing/x/mean_mm: 12.412953105774305
  phases/swing/x/max_mm: 36.30559561766658
  phases/swing/y/mean_mm: 0.06357648246094079
  phases/swing/y/max_mm: 0.5189361146514206
  phases/swing/z/mean_mm: 18.060927239848134
  phases/swing/z/max_mm: 52.327727255018665
  phases/support/x/mean_mm: 11.122675244929194
  phases/support/x/max_mm: 28.60819626158513
  phases/support/y/mean_mm: 0.06953867663953689
  phases/support/y/max_mm: 0.5125076029507039
  phases/support/z/mean_mm: 15.652188261891135
  phases/support/z/max_mm: 52.70283451455793
  error_3d_mean_mm: 21.644076759053124
  switches: 0.0
  energy_J: 65.94903386139467
  return: -2489.7283176297233
  steps: 1150.0
  time_dynamic_s: 0.0
  time_kinematic_s: 23.0
  time_dynamic_fraction: 0.0
  time_kinematic_fraction: 1.0
  reward_energy: -0.6594903386139463
  reward_switch: 0.0
  reward_termination: 0.0
  reward_tracking: -2489.06882729111
  error_3d_max_mm: 61.425675011161935
  return_std: 754.128268838222
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller kinematic --scenario model_error_large
    --trials 40 --grid-trials 40
  commit: 91d9b4afb7d8f904708a72441b1878b16fcc8316
