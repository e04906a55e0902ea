format: hexapod_env/tuned-baseline/1
name: improved-model_error_large
env_id: HexapodLeg-v1
env_kwargs:
  gain_range: 8.0
  inertia_error: 0.3
  length_error: 0.05
  mass_error: 0.3
  mount: rail
  payload_kg: 10.0
  payload_range:
  - 0.0
  - 2.0
  variant: improved
  control_mode: gains
gain_factors:
  position_kp: 5.434507072624704
  position_ki: 0.3293770062852922
  speed_kp: 4.191943724887985
  speed_ki: 0.12866318608012106
  lambda1: 4.927893830529068
  lambda2: 0.5282329389551882
  kv: 0.39783979128739655
  k_switch: 0.2420143169817435
  phi: 0.9243684935895081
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
  train_score: -2496.466995487201
  engine: ray.tune
validation:
  x/mean_mm: 11.462076780331515
  x/max_mm: 27.613557343618957
  y/mean_mm: 0.029285636936282684
  y/max_mm: 2.790225994690744
  z/mean_mm: 16.269386026747448
  z/max_mm: 37.3986780456923
  phases/homing/x/mean_mm: 11.28096981358805
  phases/homing/x/max_mm: 26.369538603815773
  phases/homing/y/mean_mm: 0.17311154390305622
  phases/homing/y/max_mm: 2.790225994690744
  phases/homing/z/mean_mm: 11.450870022346262
  phases/homing/z/max_mm: 27.544158011304496
  phases/swing/x/mean_mm: 11.876612405464147
  phases/swing/x/max_mm: 27.613557343618957
  phases/swing/y/mean_mm: 0.028861877608173873
  phases/swing/y/max_mm: 0.49274059386391644
  phases/swing/z/mean_mm: 16.05503923016953
  phases/swing/z/max_mm: 33.207739965999124
  phases/support/x/mean_mm: 11.181359555939284
  phases/support/x/max_mm: 25.77092322604811
  phases/support/y/mean_mm: 0.005632471937902031
  phases/support/y/max_mm: 0.08012995878630448
  phases/support/z/mean_mm: 17.233232124914416
  phases/support/z/max_mm: 37.3986780456923
  error_3d_mean_mm: 21.615671436297458
  switches: 7.0
  energy_J: 83.66909347719543
  return: -2487.3389061089792
  steps: 1150.0
  time_dynamic_s: 13.7871
  time_kinematic_s: 9.212900000000001
  time_dynamic_fraction: 0.5994391304347826
  time_kinematic_fraction: 0.40056086956521747
  reward_energy: -0.8366909347719546
  reward_switch: -0.7
  reward_termination: 0.0
  reward_tracking: -2485.8022151742075
  error_3d_max_mm: 43.052675840997836
  return_std: 765.8085112541618
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller improved --scenario model_error_large
    --trials 40 --grid-trials 40
  commit: 91d9b4afb7d8f904708a72441b1878b16fcc8316
