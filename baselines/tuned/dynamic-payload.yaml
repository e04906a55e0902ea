format: hexapod_env/tuned-baseline/1
name: dynamic-payload
env_id: HexapodLeg-v1
env_kwargs:
  gain_range: 8.0
  law: dynamic
  mount: rail
  payload_kg: 20.0
  variant: improved
  control_mode: gains
gain_factors:
  position_kp: 1.0
  position_ki: 1.0
  speed_kp: 1.0
  speed_ki: 1.0
  lambda1: 2.266054300570326
  lambda2: 6.591251232901065
  kv: 4.721557148136414
  k_switch: 2.525065775286515
  phi: 0.21855303898845654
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
  train_score: -6.8493646216744635
  engine: ray.tune
validation:
  x/mean_mm: 0.053903948988882844
  x/max_mm: 0.878178522731643
  y/mean_mm: 0.00038625189706097986
  y/max_mm: 0.1769321916060017
  z/mean_mm: 0.012758551209878444
  z/max_mm: 0.09179284991978065
  phases/homing/x/mean_mm: 0.0022262488980684557
  phases/homing/x/max_mm: 0.1505123219236646
  phases/homing/y/mean_mm: 0.004441896816201086
  phases/homing/y/max_mm: 0.1769321916060017
  phases/homing/z/mean_mm: 0.0009967093835703434
  phases/homing/z/max_mm: 0.042869441186477175
  phases/swing/x/mean_mm: 0.020689388236770672
  phases/swing/x/max_mm: 0.878178522731643
  phases/swing/y/mean_mm: 9.860654299764438e-18
  phases/swing/y/max_mm: 3.2655403418448015e-15
  phases/swing/z/mean_mm: 0.002447322543479598
  phases/swing/z/max_mm: 0.09179284991978065
  phases/support/x/mean_mm: 0.08742781956810271
  phases/support/x/max_mm: 0.20198308563959544
  phases/support/y/mean_mm: 2.2843376825645026e-17
  phases/support/y/max_mm: 5.304725141284787e-16
  phases/support/z/mean_mm: 0.02245227968072893
  phases/support/z/max_mm: 0.053081330683824035
  error_3d_mean_mm: 0.0561478910428404
  switches: 0.0
  energy_J: 34.483102032081675
  return: -6.801838490247457
  steps: 1150.0
  time_dynamic_s: 23.0
  time_kinematic_s: 0.0
  time_dynamic_fraction: 1.0
  time_kinematic_fraction: 0.0
  reward_energy: -0.34483102032081664
  reward_switch: 0.0
  reward_termination: 0.0
  reward_tracking: -6.457007469926649
  error_3d_max_mm: 0.8829523371405433
  return_std: 0.06662343674410087
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller dynamic --scenario payload
    --trials 40 --grid-trials 40
  commit: 91d9b4afb7d8f904708a72441b1878b16fcc8316
