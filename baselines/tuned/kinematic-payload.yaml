format: hexapod_env/tuned-baseline/1
name: kinematic-payload
env_id: HexapodLeg-v1
env_kwargs:
  gain_range: 8.0
  law: kinematic
  mount: rail
  payload_kg: 20.0
  variant: improved
  control_mode: gains
gain_factors:
  position_kp: 7.903085474767138
  position_ki: 6.267656093832834
  speed_kp: 4.107865424069633
  speed_ki: 7.999199977976763
  lambda1: 1.0
  lambda2: 1.0
  kv: 1.0
  k_switch: 1.0
  phi: 1.0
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
  train_score: -56.33634933724439
  engine: ray.tune
validation:
  x/mean_mm: 0.07975452131500702
  x/max_mm: 0.9451416563012738
  y/mean_mm: 0.018355498359645544
  y/max_mm: 2.7704355741911164
  z/mean_mm: 0.44650480562899675
  z/max_mm: 4.13469256499388
  phases/homing/x/mean_mm: 0.007882325573173404
  phases/homing/x/max_mm: 0.2049237797178416
  phases/homing/y/mean_mm: 0.15264240588362404
  phases/homing/y/max_mm: 2.7704355741911164
  phases/homing/z/mean_mm: 0.013503037011886205
  phases/homing/z/max_mm: 0.22942195514752406
  phases/swing/x/mean_mm: 0.027727084763474304
  phases/swing/x/max_mm: 0.19548579721070936
  phases/swing/y/mean_mm: 0.0073586300639124635
  phases/swing/y/max_mm: 0.22638977318300782
  phases/swing/z/mean_mm: 0.16605460990346024
  phases/swing/z/max_mm: 1.7027731483294506
  phases/support/x/mean_mm: 0.13075379801896211
  phases/support/x/max_mm: 0.9451416563012738
  phases/support/y/mean_mm: 0.004221998327448939
  phases/support/y/max_mm: 0.09145864526028658
  phases/support/z/mean_mm: 0.7290094138593343
  phases/support/z/max_mm: 4.13469256499388
  error_3d_mean_mm: 0.4800916956761839
  switches: 0.0
  energy_J: 41.5920387593563
  return: -55.62646539035471
  steps: 1150.0
  time_dynamic_s: 0.0
  time_kinematic_s: 23.0
  time_dynamic_fraction: 0.0
  time_kinematic_fraction: 1.0
  reward_energy: -0.415920387593563
  reward_switch: 0.0
  reward_termination: 0.0
  reward_tracking: -55.21054500276114
  error_3d_max_mm: 4.151891838618202
  return_std: 2.047962841709844
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller kinematic --scenario payload
    --trials 40 --grid-trials 40
  commit: 91d9b4afb7d8f904708a72441b1878b16fcc8316
