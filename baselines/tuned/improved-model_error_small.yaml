format: hexapod_env/tuned-baseline/1
name: improved-model_error_small
env_id: HexapodLeg-v1
env_kwargs:
  gain_range: 8.0
  inertia_error: 0.1
  length_error: 0.01
  mass_error: 0.1
  mount: rail
  payload_kg: 10.0
  variant: improved
  control_mode: gains
gain_factors:
  position_kp: 7.376713297127319
  position_ki: 0.7807552666497612
  speed_kp: 0.41680431181530053
  speed_ki: 0.1287652837483266
  lambda1: 6.7446186436069935
  lambda2: 1.10241470457221
  kv: 2.5458918990499675
  k_switch: 0.17951825781334232
  phi: 4.270984378347934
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
  train_score: -512.0219045984276
  engine: ray.tune
validation:
  x/mean_mm: 2.333088746829838
  x/max_mm: 7.259941407132914
  y/mean_mm: 0.0637376412227728
  y/max_mm: 4.590654416562802
  z/mean_mm: 3.3073132801241103
  z/max_mm: 12.05582598251631
  phases/homing/x/mean_mm: 2.2201931061282103
  phases/homing/x/max_mm: 7.259941407132914
  phases/homing/y/mean_mm: 0.3288996675400528
  phases/homing/y/max_mm: 4.590654416562802
  phases/homing/z/mean_mm: 2.7401992777890554
  phases/homing/z/max_mm: 12.05582598251631
  phases/swing/x/mean_mm: 2.49734294306475
  phases/swing/x/max_mm: 5.882603202905595
  phases/swing/y/mean_mm: 0.08610341386234271
  phases/swing/y/max_mm: 1.0214050903942906
  phases/swing/z/mean_mm: 3.44784883452648
  phases/swing/z/max_mm: 6.729502988023661
  phases/support/x/mean_mm: 2.228714039770593
  phases/support/x/max_mm: 5.13116264718827
  phases/support/y/mean_mm: 0.002769640690215366
  phases/support/y/max_mm: 0.0641323971105932
  phases/support/z/mean_mm: 3.2964306147115088
  phases/support/z/max_mm: 6.6041936413969715
  error_3d_mean_mm: 4.394635090504617
  switches: 9.6
  energy_J: 48.289593998313336
  return: -506.825931348014
  steps: 1150.0
  time_dynamic_s: 13.7162
  time_kinematic_s: 9.2838
  time_dynamic_fraction: 0.5963565217391305
  time_kinematic_fraction: 0.4036434782608696
  reward_energy: -0.4828959399831335
  reward_switch: -0.96
  reward_termination: 0.0
  reward_tracking: -505.3830354080309
  error_3d_max_mm: 12.2825139752487
  return_std: 152.88994601903374
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller improved --scenario model_error_small
    --trials 40 --grid-trials 40
  commit: 016b11cbb86fc10c37235ee85e544898aac98a58
