format: hexapod_env/tuned-baseline/1
name: kinematic-model_error_small
env_id: HexapodLeg-v1
env_kwargs:
  gain_range: 8.0
  inertia_error: 0.1
  law: kinematic
  length_error: 0.01
  mass_error: 0.1
  mount: rail
  payload_kg: 10.0
  variant: improved
  control_mode: gains
gain_factors:
  position_kp: 7.856968485474935
  position_ki: 3.049872778630754
  speed_kp: 3.8223823099550565
  speed_ki: 7.999494583794971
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
  train_score: -505.2013420043847
  engine: ray.tune
validation:
  x/mean_mm: 2.3239648705949074
  x/max_mm: 5.8205615023212145
  y/mean_mm: 0.037881773857781034
  y/max_mm: 2.67001152948718
  z/mean_mm: 3.316864438695698
  z/max_mm: 9.906287659878554
  phases/homing/x/mean_mm: 2.26503110249923
  phases/homing/x/max_mm: 5.163608441579981
  phases/homing/y/mean_mm: 0.21753306110919524
  phases/homing/y/max_mm: 2.67001152948718
  phases/homing/z/mean_mm: 3.2792059759435843
  phases/homing/z/max_mm: 6.163704759055033
  phases/swing/x/mean_mm: 2.4385927999919312
  phases/swing/x/max_mm: 5.347246125622103
  phases/swing/y/mean_mm: 0.016287551678439902
  phases/swing/y/max_mm: 0.6628795554463687
  phases/swing/z/mean_mm: 3.2261005967181773
  phases/swing/z/max_mm: 7.931077600527248
  phases/support/x/mean_mm: 2.247816218229753
  phases/support/x/max_mm: 5.8205615023212145
  phases/support/y/mean_mm: 0.024135559283717863
  phases/support/y/max_mm: 0.3938721810895315
  phases/support/z/mean_mm: 3.391213730637525
  phases/support/z/max_mm: 9.906287659878554
  error_3d_mean_mm: 4.372652676129108
  switches: 0.0
  energy_J: 37.04722193998084
  return: -503.22552997424737
  steps: 1150.0
  time_dynamic_s: 0.0
  time_kinematic_s: 23.0
  time_dynamic_fraction: 0.0
  time_kinematic_fraction: 1.0
  reward_energy: -0.37047221939980834
  reward_switch: 0.0
  reward_termination: 0.0
  reward_tracking: -502.8550577548473
  error_3d_max_mm: 9.945179498635488
  return_std: 152.95073636949024
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller kinematic --scenario model_error_small
    --trials 40 --grid-trials 40
  commit: 016b11cbb86fc10c37235ee85e544898aac98a58
