format: hexapod_env/tuned-baseline/1
name: threshold-friction
env_id: HexapodLeg-v1
env_kwargs:
  gain_range: 8.0
  joint_damping:
  - 0.5
  - 2.0
  joint_friction:
  - 1.0
  - 3.0
  law: threshold
  mount: rail
  payload_kg: 10.0
  variant: improved
  control_mode: gains
gain_factors:
  position_kp: 3.792472345029039
  position_ki: 3.83945206190297
  speed_kp: 6.815609980991613
  speed_ki: 7.949528913062297
  lambda1: 4.098877501203015
  lambda2: 3.0812366298806815
  kv: 0.186372542194423
  k_switch: 1.002788042608036
  phi: 0.4375240678646949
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
  train_score: -97.82907944739266
  engine: ray.tune
validation:
  x/mean_mm: 0.7216760034889991
  x/max_mm: 3.7453066239712394
  y/mean_mm: 0.017484331988829965
  y/max_mm: 2.821155571530536
  z/mean_mm: 0.26092701158014675
  z/max_mm: 1.5418342747688385
  phases/homing/x/mean_mm: 0.017825308557047323
  phases/homing/x/max_mm: 0.20466379382112765
  phases/homing/y/mean_mm: 0.1469574384817716
  phases/homing/y/max_mm: 2.821155571530536
  phases/homing/z/mean_mm: 0.02911182704863761
  phases/homing/z/max_mm: 0.20274758705463025
  phases/swing/x/mean_mm: 0.04552323216783266
  phases/swing/x/max_mm: 2.707613288725125
  phases/swing/y/mean_mm: 0.010663630975320934
  phases/swing/y/max_mm: 0.45623721711157045
  phases/swing/z/mean_mm: 0.05986205724646267
  phases/swing/z/max_mm: 0.5355882449229465
  phases/support/x/mean_mm: 1.346099031135199
  phases/support/x/max_mm: 3.7453066239712394
  phases/support/y/mean_mm: 0.0010210066668047914
  phases/support/y/max_mm: 0.04743959201484937
  phases/support/z/mean_mm: 0.45036159141899457
  phases/support/z/max_mm: 1.5418342747688385
  error_3d_mean_mm: 0.8076684608331348
  switches: 27.6
  energy_J: 21.81844403960712
  return: -95.86005743620656
  steps: 1150.0
  time_dynamic_s: 11.9795
  time_kinematic_s: 11.0205
  time_dynamic_fraction: 0.5208478260869566
  time_kinematic_fraction: 0.47915217391304354
  reward_energy: -0.21818444039607118
  reward_switch: -2.7600000000000002
  reward_termination: 0.0
  reward_tracking: -92.88187299581045
  error_3d_max_mm: 3.7873221031048145
  return_std: 2.8713788151187156
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller threshold --scenario friction
    --trials 40 --grid-trials 40
  commit: 91d9b4afb7d8f904708a72441b1878b16fcc8316
