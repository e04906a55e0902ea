format: hexapod_env/tuned-baseline/1
name: paper-actuator_lag
env_id: HexapodLeg-v1
env_kwargs:
  actuator_delay_ticks: 2
  actuator_lag: 0.005
  gain_range: 8.0
  mount: rail
  payload_kg: 10.0
  variant: paper
  control_mode: gains
gain_factors:
  position_kp: 7.2010366882744306
  position_ki: 0.5118032058583842
  speed_kp: 0.9977888409695062
  speed_ki: 0.36213664132993767
  lambda1: 5.542857020826119
  lambda2: 1.6280407487855668
  kv: 2.0699220993376626
  k_switch: 0.22362596470621096
  phi: 2.808064006940888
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
  train_score: -382.34359412127014
  engine: ray.tune
validation:
  x/mean_mm: 1.778968988670171
  x/max_mm: 9.914039248601458
  y/mean_mm: 0.01674983997096236
  y/max_mm: 0.7203788747461536
  z/mean_mm: 2.410734655159098
  z/max_mm: 11.024408838662847
  phases/homing/x/mean_mm: 1.370434179742617
  phases/homing/x/max_mm: 6.1164003664384845
  phases/homing/y/mean_mm: 0.18851515296025584
  phases/homing/y/max_mm: 0.7203788747461536
  phases/homing/z/mean_mm: 2.986246645363752
  phases/homing/z/max_mm: 10.269555718618095
  phases/swing/x/mean_mm: 1.895319540124969
  phases/swing/x/max_mm: 9.914039248601458
  phases/swing/y/mean_mm: 0.0009123234518079537
  phases/swing/y/max_mm: 0.15223634035399528
  phases/swing/z/mean_mm: 4.046797561602521
  phases/swing/z/max_mm: 11.024408838662847
  phases/support/x/mean_mm: 1.759795209900331
  phases/support/x/max_mm: 4.882090518327803
  phases/support/y/mean_mm: 4.2519544591447897e-07
  phases/support/y/max_mm: 0.00010078044514022586
  phases/support/z/mean_mm: 1.0877688102924223
  phases/support/z/max_mm: 10.981859788738557
  error_3d_mean_mm: 3.2563277364804764
  switches: 30.4
  energy_J: 188.79088827905468
  return: -379.4055985780452
  steps: 1150.0
  time_dynamic_s: 11.802000000000001
  time_kinematic_s: 11.198
  time_dynamic_fraction: 0.5131304347826087
  time_kinematic_fraction: 0.4868695652173913
  reward_energy: -1.887908882790547
  reward_switch: -3.0400000000000014
  reward_termination: 0.0
  reward_tracking: -374.4776896952548
  error_3d_max_mm: 12.582274685120272
  return_std: 0.8542458543571221
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller paper --scenario actuator_lag
    --trials 40 --grid-trials 40
  commit: 016b11cbb86fc10c37235ee85e544898aac98a58
