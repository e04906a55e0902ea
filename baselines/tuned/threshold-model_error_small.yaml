format: hexapod_env/tuned-baseline/1
name: threshold-model_error_small
env_id: HexapodLeg-v1
env_kwargs:
  gain_range: 8.0
  inertia_error: 0.1
  law: threshold
  length_error: 0.01
  mass_error: 0.1
  mount: rail
  payload_kg: 10.0
  variant: improved
  control_mode: gains
gain_factors:
  position_kp: 1.8139228681850592
  position_ki: 7.487254036496481
  speed_kp: 1.3201126271120789
  speed_ki: 6.7722566541078
  lambda1: 0.8681587483518571
  lambda2: 0.20929823621805863
  kv: 0.8094134015505109
  k_switch: 2.1448367118156337
  phi: 1.8693333061207682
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
  train_score: -539.1324540898527
  engine: ray.tune
validation:
  x/mean_mm: 2.5760511672101662
  x/max_mm: 7.998695504625508
  y/mean_mm: 0.08142179768956949
  y/max_mm: 4.144497217914523
  z/mean_mm: 3.3409346020118327
  z/max_mm: 7.390237740422245
  phases/homing/x/mean_mm: 2.8342997118788373
  phases/homing/x/max_mm: 6.618984826749025
  phases/homing/y/mean_mm: 0.4408177076123424
  phases/homing/y/max_mm: 4.144497217914523
  phases/homing/z/mean_mm: 3.079015498439547
  phases/homing/z/max_mm: 6.44378114483124
  phases/swing/x/mean_mm: 2.5140552669210074
  phases/swing/x/max_mm: 7.810788699864679
  phases/swing/y/mean_mm: 0.07170032444222842
  phases/swing/y/max_mm: 3.080271784650057
  phases/swing/z/mean_mm: 3.222469383729839
  phases/swing/z/max_mm: 7.334195477174843
  phases/support/x/mean_mm: 2.5795066683155903
  phases/support/x/max_mm: 7.998695504625508
  phases/support/y/mean_mm: 0.028813584304613137
  phases/support/y/max_mm: 0.6567598497988951
  phases/support/z/mean_mm: 3.473436699652043
  phases/support/z/max_mm: 7.390237740422245
  error_3d_mean_mm: 4.636951441302736
  switches: 35.0
  energy_J: 20.13443811367258
  return: -536.9507601309512
  steps: 1150.0
  time_dynamic_s: 13.4054
  time_kinematic_s: 9.5946
  time_dynamic_fraction: 0.5828434782608696
  time_kinematic_fraction: 0.4171565217391304
  reward_energy: -0.2013443811367257
  reward_switch: -3.499999999999999
  reward_termination: 0.0
  reward_tracking: -533.2494157498146
  error_3d_max_mm: 8.755184228255255
  return_std: 138.2842441741074
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller threshold --scenario model_error_small
    --trials 40 --grid-trials 40
  commit: 016b11cbb86fc10c37235ee85e544898aac98a58
