format: hexapod_env/tuned-baseline/1
name: dynamic-rough
env_id: HexapodLeg-v1
env_kwargs:
  gain_range: 8.0
  law: dynamic
  mount: rail
  payload_kg: 10.0
  terrain: rough
  variant: improved
  control_mode: gains
gain_factors:
  position_kp: 1.0
  position_ki: 1.0
  speed_kp: 1.0
  speed_ki: 1.0
  lambda1: 6.718162796114348
  lambda2: 7.06109841675023
  kv: 2.329447767656133
  k_switch: 3.5739334991093217
  phi: 0.19144183062056325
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
  train_score: -22.199117519779065
  engine: ray.tune
validation:
  x/mean_mm: 0.11726089679620133
  x/max_mm: 5.921010385303988
  y/mean_mm: 0.0033210811711224244
  y/max_mm: 0.38404988743468305
  z/mean_mm: 0.044111555391911556
  z/max_mm: 1.9887610478672713
  phases/homing/x/mean_mm: 0.13492349105744944
  phases/homing/x/max_mm: 5.921010385303988
  phases/homing/y/mean_mm: 0.006086254108868294
  phases/homing/y/max_mm: 0.38404988743468305
  phases/homing/z/mean_mm: 0.018684581076724417
  phases/homing/z/max_mm: 0.8390245771723315
  phases/swing/x/mean_mm: 0.05398507384528538
  phases/swing/x/max_mm: 2.7133024355412427
  phases/swing/y/mean_mm: 0.0005506761141646015
  phases/swing/y/max_mm: 0.039144372889299395
  phases/swing/z/mean_mm: 0.017659213436344443
  phases/swing/z/max_mm: 0.924713475879857
  phases/support/x/mean_mm: 0.16177399829918024
  phases/support/x/max_mm: 3.9192327966359186
  phases/support/y/mean_mm: 0.004938022807549814
  phases/support/y/max_mm: 0.16814673712712525
  phases/support/z/mean_mm: 0.06818864091111808
  phases/support/z/max_mm: 1.9887610478672713
  error_3d_mean_mm: 0.130091682336979
  switches: 0.0
  energy_J: 56.58904644981644
  return: -15.52643393325074
  steps: 1150.0
  time_dynamic_s: 23.0
  time_kinematic_s: 0.0
  time_dynamic_fraction: 1.0
  time_kinematic_fraction: 0.0
  reward_energy: -0.5658904644981645
  reward_switch: 0.0
  reward_termination: 0.0
  reward_tracking: -14.960543468752581
  error_3d_max_mm: 5.979397591175254
  return_std: 7.490495579934054
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller dynamic --scenario rough --trials
    40 --grid-trials 40
  commit: 91d9b4afb7d8f904708a72441b1878b16fcc8316
