format: hexapod_env/tuned-baseline/1
name: dynamic-model_error_small
env_id: HexapodLeg-v1
env_kwargs:
  gain_range: 8.0
  inertia_error: 0.1
  law: dynamic
  length_error: 0.01
  mass_error: 0.1
  mount: rail
  payload_kg: 10.0
  variant: improved
  control_mode: gains
gain_factors:
  position_kp: 1.0
  position_ki: 1.0
  speed_kp: 1.0
  speed_ki: 1.0
  lambda1: 6.792945001550429
  lambda2: 3.9746234633804716
  kv: 3.580263409534909
  k_switch: 4.858167671254355
  phi: 0.5792273249791223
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
  train_score: -502.2326089820251
  engine: ray.tune
validation:
  x/mean_mm: 2.321713403578222
  x/max_mm: 5.3362577244605305
  y/mean_mm: 0.0009791379817320927
  y/max_mm: 0.28622230638820667
  z/mean_mm: 3.264289969106791
  z/max_mm: 6.281365769750025
  phases/homing/x/mean_mm: 2.2763587168812403
  phases/homing/x/max_mm: 5.326211867150793
  phases/homing/y/mean_mm: 0.011215922290248943
  phases/homing/y/max_mm: 0.28622230638820667
  phases/homing/z/mean_mm: 3.3160467263384135
  phases/homing/z/max_mm: 5.6634672337427805
  phases/swing/x/mean_mm: 2.4489395327699537
  phases/swing/x/max_mm: 5.3362577244605305
  phases/swing/y/mean_mm: 9.813229340632665e-06
  phases/swing/y/max_mm: 0.0009099383199748479
  phases/swing/z/mean_mm: 3.216388471697134
  phases/swing/z/max_mm: 6.281365769750025
  phases/support/x/mean_mm: 2.233852921133919
  phases/support/x/max_mm: 4.838532516688504
  phases/support/y/mean_mm: 8.279395467571654e-10
  phases/support/y/max_mm: 9.948680524815413e-08
  phases/support/z/mean_mm: 3.2915899659587624
  phases/support/z/max_mm: 6.063000102454863
  error_3d_mean_mm: 4.339073214401266
  switches: 0.0
  energy_J: 41.53818512771953
  return: -499.4088015074226
  steps: 1150.0
  time_dynamic_s: 23.0
  time_kinematic_s: 0.0
  time_dynamic_fraction: 1.0
  time_kinematic_fraction: 0.0
  reward_energy: -0.4153818512771955
  reward_switch: 0.0
  reward_termination: 0.0
  reward_tracking: -498.9934196561455
  error_3d_max_mm: 7.227573731026678
  return_std: 154.06189778597732
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller dynamic --scenario model_error_small
    --trials 40 --grid-trials 40
  commit: 016b11cbb86fc10c37235ee85e544898aac98a58
