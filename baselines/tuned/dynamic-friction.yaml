format: hexapod_env/tuned-baseline/1
name: dynamic-friction
env_id: HexapodLeg-v1
env_kwargs:
  gain_range: 8.0
  joint_damping:
  - 0.5
  - 2.0
  joint_friction:
  - 1.0
  - 3.0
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
  lambda1: 7.887244524483566
  lambda2: 7.9992204188680205
  kv: 6.457337135089873
  k_switch: 1.9214013425428058
  phi: 0.2592677677128624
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
  train_score: -5.821325482403249
  engine: ray.tune
validation:
  x/mean_mm: 0.04358060737595958
  x/max_mm: 0.35753619436029727
  y/mean_mm: 0.0003733321357923777
  y/max_mm: 0.13346204264811098
  z/mean_mm: 0.012324398836871158
  z/max_mm: 0.08988451406155562
  phases/homing/x/mean_mm: 0.011483063035055358
  phases/homing/x/max_mm: 0.3251070005627182
  phases/homing/y/mean_mm: 0.004292593677129382
  phases/homing/y/max_mm: 0.13346204264811098
  phases/homing/z/mean_mm: 0.00625088856296428
  phases/homing/z/max_mm: 0.08988451406155562
  phases/swing/x/mean_mm: 0.029132579867424725
  phases/swing/x/max_mm: 0.35753619436029727
  phases/swing/y/mean_mm: 1.613076409138578e-07
  phases/swing/y/max_mm: 2.260898622590631e-05
  phases/swing/z/mean_mm: 0.009554751212696591
  phases/swing/z/max_mm: 0.057314246220796505
  phases/support/x/mean_mm: 0.059766218730844776
  phases/support/x/max_mm: 0.16393839665390653
  phases/support/y/mean_mm: 1.6474726737816555e-14
  phases/support/y/max_mm: 3.297917230968099e-12
  phases/support/z/mean_mm: 0.015413886267319895
  phases/support/z/max_mm: 0.041486409714908135
  error_3d_mean_mm: 0.04631442331747016
  switches: 0.0
  energy_J: 38.827364822008846
  return: -5.714432329729157
  steps: 1150.0
  time_dynamic_s: 23.0
  time_kinematic_s: 0.0
  time_dynamic_fraction: 1.0
  time_kinematic_fraction: 0.0
  reward_energy: -0.3882736482200884
  reward_switch: 0.0
  reward_termination: 0.0
  reward_tracking: -5.326158681509068
  error_3d_max_mm: 0.35978575944667596
  return_std: 0.17490826610584373
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller dynamic --scenario friction
    --trials 40 --grid-trials 40
  commit: 91d9b4afb7d8f904708a72441b1878b16fcc8316
