format: hexapod_env/tuned-baseline/1
name: threshold-payload
env_id: HexapodLeg-v1
env_kwargs:
  gain_range: 8.0
  law: threshold
  mount: rail
  payload_kg: 20.0
  variant: improved
  control_mode: gains
gain_factors:
  position_kp: 1.1986552302790567
  position_ki: 4.120130732783687
  speed_kp: 6.783400285000423
  speed_ki: 3.027015276409042
  lambda1: 0.4857872340178885
  lambda2: 3.3311832260238803
  kv: 0.7998825218632376
  k_switch: 6.745742314645396
  phi: 0.12621576591878408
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
  train_score: -38.50928426612119
  engine: ray.tune
validation:
  x/mean_mm: 0.20409574647145673
  x/max_mm: 3.1128911304542095
  y/mean_mm: 0.03245592925668474
  y/max_mm: 2.0892316126974313
  z/mean_mm: 0.13972787916234858
  z/max_mm: 1.755467093248475
  phases/homing/x/mean_mm: 0.029657529902589647
  phases/homing/x/max_mm: 0.130453809876123
  phases/homing/y/mean_mm: 0.21509004684696426
  phases/homing/y/max_mm: 2.0892316126974313
  phases/homing/z/mean_mm: 0.08794878298474201
  phases/homing/z/max_mm: 0.5423378387733324
  phases/swing/x/mean_mm: 0.27687110623348304
  phases/swing/x/max_mm: 3.1128911304542095
  phases/swing/y/mean_mm: 0.029277490194976896
  phases/swing/y/max_mm: 0.2560105118773914
  phases/swing/z/mean_mm: 0.2568489584944801
  phases/swing/z/max_mm: 1.755467093248475
  phases/support/x/mean_mm: 0.1785872627447482
  phases/support/x/max_mm: 0.7461895081471437
  phases/support/y/mean_mm: 0.0044007389545856835
  phases/support/y/max_mm: 0.13090165114532792
  phases/support/z/mean_mm: 0.06051691902618443
  phases/support/z/max_mm: 0.24549150041686119
  error_3d_mean_mm: 0.2974835819221616
  switches: 29.0
  energy_J: 33.88867905484142
  return: -37.449498711597
  steps: 1150.0
  time_dynamic_s: 12.124
  time_kinematic_s: 10.876
  time_dynamic_fraction: 0.5271304347826087
  time_kinematic_fraction: 0.4728695652173913
  reward_energy: -0.3388867905484142
  reward_switch: -2.8999999999999995
  reward_termination: 0.0
  reward_tracking: -34.21061192104857
  error_3d_max_mm: 3.3253321823463824
  return_std: 2.2292123600503744
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller threshold --scenario payload
    --trials 40 --grid-trials 40
  commit: 91d9b4afb7d8f904708a72441b1878b16fcc8316
