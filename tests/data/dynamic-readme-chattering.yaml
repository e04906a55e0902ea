format: hexapod_env/tuned-baseline/1
name: dynamic-readme
env_id: HexapodLeg-v1
env_kwargs:
  force_noise_std: 0.5
  gain_range: 8.0
  law: dynamic
  mount: rail
  payload_kg: 10.0
  proximity_noise_std: 0.001
  terrain: rough
  variant: improved
  control_mode: gains
gain_factors:
  position_kp: 1.0
  position_ki: 1.0
  speed_kp: 1.0
  speed_ki: 1.0
  lambda1: 5.2654144387033
  lambda2: 7.02576583675709
  kv: 2.766402465280134
  k_switch: 7.4869830956111
  phi: 0.3883204324779108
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
  train_score: -18.289950027670475
  engine: ray.tune
validation:
  x/mean_mm: 0.10002420020020208
  x/max_mm: 5.492120372322856
  y/mean_mm: 0.002583511113524304
  y/max_mm: 0.3917719447995093
  z/mean_mm: 0.03660825236208435
  z/max_mm: 1.2288318046196345
  phases/homing/x/mean_mm: 0.1285730760417076
  phases/homing/x/max_mm: 5.492120372322856
  phases/homing/y/mean_mm: 0.005029525305861137
  phases/homing/y/max_mm: 0.3917719447995093
  phases/homing/z/mean_mm: 0.019447714380313213
  phases/homing/z/max_mm: 0.8439804353197466
  phases/swing/x/mean_mm: 0.04645960626081714
  phases/swing/x/max_mm: 1.7736452278462878
  phases/swing/y/mean_mm: 0.0006250775589509393
  phases/swing/y/max_mm: 0.08468815475883236
  phases/swing/z/mean_mm: 0.015243095982208363
  phases/swing/z/max_mm: 0.8049630990949463
  phases/support/x/mean_mm: 0.13543949968115657
  phases/support/x/max_mm: 2.42616064569956
  phases/support/y/mean_mm: 0.003644667247398188
  phases/support/y/max_mm: 0.1590629513463219
  phases/support/z/mean_mm: 0.055492209310619864
  phases/support/z/max_mm: 1.2288318046196345
  error_3d_mean_mm: 0.11062966174077075
  switches: 0.0
  energy_J: 65.92349070039593
  return: -13.381646007192591
  steps: 1150.0
  time_dynamic_s: 23.0
  time_kinematic_s: 0.0
  time_dynamic_fraction: 1.0
  time_kinematic_fraction: 0.0
  reward_energy: -0.659234907003959
  reward_switch: 0.0
  reward_termination: 0.0
  reward_tracking: -12.722411100188637
  error_3d_max_mm: 5.555021995923188
  return_std: 6.779330953637198
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller dynamic --scenario readme --trials
    40 --grid-trials 40
  commit: 98b9f23d3842b63d0e3be1d415841310488655ad
