format: hexapod_env/tuned-baseline/1
name: threshold-model_error_large
env_id: HexapodLeg-v1
env_kwargs:
  gain_range: 8.0
  inertia_error: 0.3
  law: threshold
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
  position_kp: 6.981793907578529
  position_ki: 0.4858982321344081
  speed_kp: 0.8565621867038177
  speed_ki: 0.13935098612410327
  lambda1: 2.8786576258369148
  lambda2: 5.089195812051761
  kv: 1.479241189741134
  k_switch: 0.3239076652033045
  phi: 1.6913761559560423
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
  train_score: -2578.675126600061
  engine: ray.tune
validation:
  x/mean_mm: 11.975774808364818
  x/max_mm: 78.9474622344511
  y/mean_mm: 0.06631587525339179
  y/max_mm: 5.2703508049641
  z/mean_mm: 16.28626514789385
  z/max_mm: 82.74549690611587
  phases/homing/x/mean_mm: 12.288780789538345
  phases/homing/x/max_mm: 35.4744120861429
  phases/homing/y/mean_mm: 0.508327691882175
  phases/homing/y/max_mm: 5.2703508049641
  phases/homing/z/mean_mm: 15.38346828550597
  phases/homing/z/max_mm: 31.015899233601594
  phases/swing/x/mean_mm: 13.050251863108608
  phases/swing/x/max_mm: 78.9474622344511
  phases/swing/y/mean_mm: 0.0434420949929408
  phases/swing/y/max_mm: 0.6309175654870607
  phases/swing/z/mean_mm: 16.195524109271883
  phases/swing/z/max_mm: 39.513070258598404
  phases/support/x/mean_mm: 11.117749353778056
  phases/support/x/max_mm: 26.613645671966808
  phases/support/y/mean_mm: 0.009802574343932809
  phases/support/y/max_mm: 0.439673874334751
  phases/support/z/mean_mm: 16.504787070591643
  phases/support/z/max_mm: 82.74549690611587
  error_3d_mean_mm: 21.927576294990054
  switches: 145.2
  energy_J: 86.48693665734537
  return: -2537.056143290428
  steps: 1150.0
  time_dynamic_s: 13.834700000000002
  time_kinematic_s: 9.1653
  time_dynamic_fraction: 0.6015086956521739
  time_kinematic_fraction: 0.3984913043478261
  reward_energy: -0.8648693665734537
  reward_switch: -14.52000000000002
  reward_termination: 0.0
  reward_tracking: -2521.6712739238565
  error_3d_max_mm: 87.94652788900196
  return_std: 774.1560883670805
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller threshold --scenario model_error_large
    --trials 40 --grid-trials 40
  commit: 91d9b4afb7d8f904708a72441b1878b16fcc8316
