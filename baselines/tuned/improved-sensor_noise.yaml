format: hexapod_env/tuned-baseline/1
name: improved-sensor_noise
env_id: HexapodLeg-v1
env_kwargs:
  encoder_resolution: 0.001
  force_noise_std: 0.5
  gain_range: 8.0
  mount: rail
  payload_kg: 10.0
  proximity_noise_std: 0.001
  sensor_latency_ticks: 2
  variant: improved
  control_mode: gains
gain_factors:
  position_kp: 0.522367680687902
  position_ki: 1.2634258949543302
  speed_kp: 0.29415506225678717
  speed_ki: 3.938720016518445
  lambda1: 0.2630102126881593
  lambda2: 4.10445297280463
  kv: 0.13369101609209336
  k_switch: 6.14102516460765
  phi: 0.5530788332534747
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
  train_score: -142.88043914670766
  engine: ray.tune
validation:
  x/mean_mm: 0.41948428890412703
  x/max_mm: 2.4845004798760284
  y/mean_mm: 0.518294772388023
  y/max_mm: 8.022071637080527
  z/mean_mm: 0.268950179397255
  z/max_mm: 2.374505056332299
  phases/homing/x/mean_mm: 0.3751138068070087
  phases/homing/x/max_mm: 2.1661915201806323
  phases/homing/y/mean_mm: 1.2540659653160222
  phases/homing/y/max_mm: 8.022071637080527
  phases/homing/z/mean_mm: 0.726429915095061
  phases/homing/z/max_mm: 2.374505056332299
  phases/swing/x/mean_mm: 0.31749153410884307
  phases/swing/x/max_mm: 2.4845004798760284
  phases/swing/y/mean_mm: 0.8505566026491238
  phases/swing/y/max_mm: 6.626370146766269
  phases/swing/z/mean_mm: 0.17711759869012073
  phases/swing/z/max_mm: 1.0571488711541566
  phases/support/x/mean_mm: 0.5033739353501098
  phases/support/x/max_mm: 2.26201342584928
  phases/support/y/mean_mm: 0.14646986753753072
  phases/support/y/max_mm: 1.956313347384298
  phases/support/z/mean_mm: 0.26157799231130474
  phases/support/z/max_mm: 0.9939975468942208
  error_3d_mean_mm: 0.966681974716367
  switches: 9.4
  energy_J: 64.55448886084349
  return: -112.75397198099067
  steps: 1150.0
  time_dynamic_s: 13.6337
  time_kinematic_s: 9.366299999999999
  time_dynamic_fraction: 0.5927695652173913
  time_kinematic_fraction: 0.4072304347826087
  reward_energy: -0.6455448886084345
  reward_switch: -0.9400000000000001
  reward_termination: 0.0
  reward_tracking: -111.16842709238225
  error_3d_max_mm: 8.022281975646877
  return_std: 57.48320964766304
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller improved --scenario sensor_noise
    --trials 40 --grid-trials 40
  commit: 016b11cbb86fc10c37235ee85e544898aac98a58
