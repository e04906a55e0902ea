format: hexapod_env/tuned-baseline/1
name: threshold-readme
env_id: HexapodLeg-v1
env_kwargs:
  force_noise_std: 0.5
  gain_range: 8.0
  law: threshold
  mount: rail
  payload_kg: 10.0
  proximity_noise_std: 0.001
  terrain: rough
  variant: improved
  control_mode: gains
gain_factors:
  position_kp: 3.1158736468275
  position_ki: 4.8090162248190875
  speed_kp: 2.268128089499551
  speed_ki: 6.533434080652305
  lambda1: 4.8738948776762
  lambda2: 0.1371686865546129
  kv: 0.3305894126536521
  k_switch: 2.636332776272128
  phi: 1.286003743706547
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
  train_score: -163.2501322666489
  engine: ray.tune
validation:
  x/mean_mm: 0.5673092072998298
  x/max_mm: 8.941755099778126
  y/mean_mm: 0.09865063368103576
  y/max_mm: 5.348971299577095
  z/mean_mm: 0.24475347970507108
  z/max_mm: 4.0869962165273055
  phases/homing/x/mean_mm: 0.5566986381823988
  phases/homing/x/max_mm: 8.941755099778126
  phases/homing/y/mean_mm: 0.12853279901565923
  phases/homing/y/max_mm: 5.348971299577095
  phases/homing/z/mean_mm: 0.10731147242177123
  phases/homing/z/max_mm: 1.1411019406073475
  phases/swing/x/mean_mm: 0.1496353342923649
  phases/swing/x/max_mm: 7.376275120562214
  phases/swing/y/mean_mm: 0.03152651521933161
  phases/swing/y/max_mm: 0.4877747609333118
  phases/swing/z/mean_mm: 0.0676854234211527
  phases/swing/z/max_mm: 1.6865749857220003
  phases/support/x/mean_mm: 0.8823330402416671
  phases/support/x/max_mm: 4.395174420280451
  phases/support/y/mean_mm: 0.14401336163820994
  phases/support/y/max_mm: 1.7145323014539595
  phases/support/z/mean_mm: 0.40046152313189304
  phases/support/z/max_mm: 4.0869962165273055
  error_3d_mean_mm: 0.6919497788976888
  switches: 632.0
  energy_J: 59.177455192082824
  return: -143.36599912515504
  steps: 1150.0
  time_dynamic_s: 11.674
  time_kinematic_s: 11.326
  time_dynamic_fraction: 0.5075652173913043
  time_kinematic_fraction: 0.4924347826086956
  reward_energy: -0.5917745519208281
  reward_switch: -63.200000000000216
  reward_termination: 0.0
  reward_tracking: -79.5742245732342
  error_3d_max_mm: 9.011290985635396
  return_std: 30.992708804704044
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller threshold --scenario readme
    --trials 40 --grid-trials 40
  commit: 98b9f23d3842b63d0e3be1d415841310488655ad
