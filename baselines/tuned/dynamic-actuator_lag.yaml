format: hexapod_env/tuned-baseline/1
name: dynamic-actuator_lag
env_id: HexapodLeg-v1
env_kwargs:
  actuator_delay_ticks: 2
  actuator_lag: 0.005
  gain_range: 8.0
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
  lambda1: 0.529669134895026
  lambda2: 3.359757006039521
  kv: 1.5732914564408478
  k_switch: 0.42921734144512697
  phi: 0.4602788698556033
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
  train_score: -136.35006361668192
  engine: ray.tune
validation:
  x/mean_mm: 0.6318398512137099
  x/max_mm: 5.705645096503869
  y/mean_mm: 0.005253113509144868
  y/max_mm: 1.0544088165531205
  z/mean_mm: 0.8367910707981231
  z/max_mm: 9.95323436427431
  phases/homing/x/mean_mm: 0.010252928395474035
  phases/homing/x/max_mm: 0.09366970914972483
  phases/homing/y/mean_mm: 0.06036453518520938
  phases/homing/y/max_mm: 1.0544088165531205
  phases/homing/z/mean_mm: 0.01457110375820408
  phases/homing/z/max_mm: 0.3828375002363771
  phases/swing/x/mean_mm: 0.039345230798384714
  phases/swing/x/max_mm: 1.291074944106907
  phases/swing/y/mean_mm: 1.0282253342497721e-05
  phases/swing/y/max_mm: 0.0016103073063390319
  phases/swing/z/mean_mm: 0.03172720589716317
  phases/swing/z/max_mm: 0.8187295966213259
  phases/support/x/mean_mm: 1.1798086369949101
  phases/support/x/max_mm: 5.705645096503869
  phases/support/y/mean_mm: 4.985891444713647e-12
  phases/support/y/max_mm: 2.5724066679213524e-10
  phases/support/z/mean_mm: 1.5776256306471628
  phases/support/z/max_mm: 9.95323436427431
  error_3d_mean_mm: 1.1484593238102705
  switches: 0.0
  energy_J: 379.18308260035576
  return: -135.86465306418464
  steps: 1150.0
  time_dynamic_s: 23.0
  time_kinematic_s: 0.0
  time_dynamic_fraction: 1.0
  time_kinematic_fraction: 0.0
  reward_energy: -3.791830826003558
  reward_switch: 0.0
  reward_termination: 0.0
  reward_tracking: -132.07282223818112
  error_3d_max_mm: 10.027377321860602
  return_std: 0.6817503248765049
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller dynamic --scenario actuator_lag
    --trials 40 --grid-trials 40
  commit: 016b11cbb86fc10c37235ee85e544898aac98a58
