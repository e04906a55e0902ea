format: hexapod_env/tuned-baseline/1
name: threshold-rough
env_id: HexapodLeg-v1
env_kwargs:
  gain_range: 8.0
  law: threshold
  mount: rail
  payload_kg: 10.0
  terrain: rough
  variant: improved
  control_mode: gains
gain_factors:
  position_kp: 0.4122194245225734
  position_ki: 5.4493482970324205
  speed_kp: 2.0522893280923564
  speed_ki: 5.16584926913484
  lambda1: 5.991836961390089
  lambda2: 0.6781422907762796
  kv: 0.20312563001562683
  k_switch: 3.0217681580147477
  phi: 1.2009292890609924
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
  train_score: -179.50540284888302
  engine: ray.tune
validation:
  x/mean_mm: 0.7434338290663574
  x/max_mm: 11.212014855687736
  y/mean_mm: 0.22516621873311382
  y/max_mm: 8.395872227245569
  z/mean_mm: 0.35522301944731993
  z/max_mm: 9.137478789706721
  phases/homing/x/mean_mm: 0.6068994274546833
  phases/homing/x/max_mm: 8.998659566779367
  phases/homing/y/mean_mm: 0.3696221883526603
  phases/homing/y/max_mm: 8.395872227245569
  phases/homing/z/mean_mm: 0.3455468958999477
  phases/homing/z/max_mm: 1.357875214349713
  phases/swing/x/mean_mm: 0.34069755020737313
  phases/swing/x/max_mm: 11.006944713131045
  phases/swing/y/mean_mm: 0.25139863650652294
  phases/swing/y/max_mm: 6.6348969727314975
  phases/swing/z/mean_mm: 0.1826166750572646
  phases/swing/z/max_mm: 2.60397414266067
  phases/support/x/mean_mm: 1.068241771812541
  phases/support/x/max_mm: 11.212014855687736
  phases/support/y/mean_mm: 0.181415910466466
  phases/support/y/max_mm: 3.0530570415160647
  phases/support/z/mean_mm: 0.4862904649977568
  phases/support/z/max_mm: 9.137478789706721
  error_3d_mean_mm: 1.0029207199878756
  switches: 606.3
  energy_J: 59.93118497533253
  return: -176.56519464835887
  steps: 1150.0
  time_dynamic_s: 11.547799999999999
  time_kinematic_s: 11.452200000000001
  time_dynamic_fraction: 0.5020782608695652
  time_kinematic_fraction: 0.4979217391304348
  reward_energy: -0.5993118497533253
  reward_switch: -60.63000000000021
  reward_termination: 0.0
  reward_tracking: -115.33588279860567
  error_3d_max_mm: 12.632518285906391
  return_std: 53.986604233346945
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller threshold --scenario rough
    --trials 40 --grid-trials 40
  commit: 91d9b4afb7d8f904708a72441b1878b16fcc8316
