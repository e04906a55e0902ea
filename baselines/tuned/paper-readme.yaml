format: hexapod_env/tuned-baseline/1
name: paper-readme
env_id: HexapodLeg-v1
env_kwargs:
  force_noise_std: 0.5
  gain_range: 8.0
  mount: rail
  payload_kg: 10.0
  proximity_noise_std: 0.001
  terrain: rough
  variant: paper
  control_mode: gains
gain_factors:
  position_kp: 7.286458692414527
  position_ki: 0.16590445360683428
  speed_kp: 1.0121666952746335
  speed_ki: 0.16049396103891075
  lambda1: 6.627524260066049
  lambda2: 2.577430225077841
  kv: 3.2484017804377374
  k_switch: 0.2431791233419032
  phi: 4.870664437694283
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
  train_score: -234.8746691345531
  engine: ray.tune
validation:
  x/mean_mm: 0.8654859659729199
  x/max_mm: 6.313576440464319
  y/mean_mm: 0.02212989013559827
  y/max_mm: 0.5906509268969509
  z/mean_mm: 1.6194285561944664
  z/max_mm: 8.991803801131182
  phases/homing/x/mean_mm: 0.8784698462820411
  phases/homing/x/max_mm: 3.8343037981166948
  phases/homing/y/mean_mm: 0.15157546932985072
  phases/homing/y/max_mm: 0.5906509268969509
  phases/homing/z/mean_mm: 2.644902795475072
  phases/homing/z/max_mm: 8.73502296803208
  phases/swing/x/mean_mm: 1.0254666325930395
  phases/swing/x/max_mm: 6.203915303827606
  phases/swing/y/mean_mm: 0.0032619756743898437
  phases/swing/y/max_mm: 0.33519028039879684
  phases/swing/z/mean_mm: 3.078296390692795
  phases/swing/z/max_mm: 8.991803801131182
  phases/support/x/mean_mm: 0.7433364859563101
  phases/support/x/max_mm: 6.313576440464319
  phases/support/y/mean_mm: 0.014706562782462521
  phases/support/y/max_mm: 0.2526447959200232
  phases/support/z/mean_mm: 0.3543653071072853
  phases/support/z/max_mm: 2.3689058447615707
  error_3d_mean_mm: 1.9976865562991026
  switches: 11.8
  energy_J: 44.11317134700261
  return: -231.35508568786685
  steps: 1150.0
  time_dynamic_s: 12.0566
  time_kinematic_s: 10.9434
  time_dynamic_fraction: 0.5242000000000001
  time_kinematic_fraction: 0.4757999999999999
  reward_energy: -0.4411317134700263
  reward_switch: -1.1800000000000002
  reward_termination: 0.0
  reward_tracking: -229.7339539743969
  error_3d_max_mm: 9.009761215109801
  return_std: 7.490510731966029
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller paper --scenario readme --trials
    40 --grid-trials 40
  commit: 98b9f23d3842b63d0e3be1d415841310488655ad
