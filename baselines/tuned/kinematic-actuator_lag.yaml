format: hexapod_env/tuned-baseline/1
name: kinematic-actuator_lag
env_id: HexapodLeg-v1
env_kwargs:
  actuator_delay_ticks: 2
  actuator_lag: 0.005
  gain_range: 8.0
  law: kinematic
  mount: rail
  payload_kg: 10.0
  variant: improved
  control_mode: gains
gain_factors:
  position_kp: 3.799542611036497
  position_ki: 0.5089818773577532
  speed_kp: 1.5669868459024952
  speed_ki: 4.625470068636739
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
  train_score: -155.20789299498105
  engine: ray.tune
validation:
  x/mean_mm: 0.3709008573212061
  x/max_mm: 2.5959239912680676
  y/mean_mm: 0.13908720601839347
  y/max_mm: 4.365747286268207
  z/mean_mm: 1.1018082767335406
  z/max_mm: 8.569062468974264
  phases/homing/x/mean_mm: 0.08014579526833185
  phases/homing/x/max_mm: 0.8203946207114843
  phases/homing/y/mean_mm: 0.49249796743435076
  phases/homing/y/max_mm: 4.365747286268207
  phases/homing/z/mean_mm: 0.08928801809428778
  phases/homing/z/max_mm: 0.9563414876054832
  phases/swing/x/mean_mm: 0.12701955146898847
  phases/swing/x/max_mm: 2.5959239912680676
  phases/swing/y/mean_mm: 0.09940105410003656
  phases/swing/y/max_mm: 1.2192887700014927
  phases/swing/z/mean_mm: 0.41014412101909936
  phases/swing/z/max_mm: 4.665438579158687
  phases/support/x/mean_mm: 0.6022710137191817
  phases/support/x/max_mm: 1.9317698375805603
  phases/support/y/mean_mm: 0.10995002638783494
  phases/support/y/max_mm: 1.3054231074088898
  phases/support/z/mean_mm: 1.7893097699592473
  phases/support/z/max_mm: 8.569062468974264
  error_3d_mean_mm: 1.3024124794367782
  switches: 0.0
  energy_J: 43.5287077257997
  return: -150.2127222124875
  steps: 1150.0
  time_dynamic_s: 0.0
  time_kinematic_s: 23.0
  time_dynamic_fraction: 0.0
  time_kinematic_fraction: 1.0
  reward_energy: -0.4352870772579972
  reward_switch: 0.0
  reward_termination: 0.0
  reward_tracking: -149.7774351352295
  error_3d_max_mm: 8.636006835644206
  return_std: 9.445741397944083
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller kinematic --scenario actuator_lag
    --trials 40 --grid-trials 40
  commit: 016b11cbb86fc10c37235ee85e544898aac98a58
