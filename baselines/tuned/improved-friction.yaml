format: hexapod_env/tuned-baseline/1
name: improved-friction
env_id: HexapodLeg-v1
env_kwargs:
  gain_range: 8.0
  joint_damping:
  - 0.5
  - 2.0
  joint_friction:
  - 1.0
  - 3.0
  mount: rail
  payload_kg: 10.0
  variant: improved
  control_mode: gains
gain_factors:
  position_kp: 5.423736647691229
  position_ki: 0.6900935717640713
  speed_kp: 6.823525803802429
  speed_ki: 2.127683463955804
  lambda1: 0.1376651575205478
  lambda2: 5.39346840919473
  kv: 2.9398754688434448
  k_switch: 4.189372723864807
  phi: 0.19429776704763185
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
  train_score: -25.5981435681762
  engine: ray.tune
validation:
  x/mean_mm: 0.1352939332134426
  x/max_mm: 1.1181752507308795
  y/mean_mm: 0.034419185279734206
  y/max_mm: 2.757746307589958
  z/mean_mm: 0.0836999449075313
  z/max_mm: 0.6108956585113567
  phases/homing/x/mean_mm: 0.027886379610827888
  phases/homing/x/max_mm: 0.20861432048491918
  phases/homing/y/mean_mm: 0.13114222053157426
  phases/homing/y/max_mm: 2.757746307589958
  phases/homing/z/mean_mm: 0.05508730811870823
  phases/homing/z/max_mm: 0.2575301479470493
  phases/swing/x/mean_mm: 0.10007773118297705
  phases/swing/x/max_mm: 1.1181752507308795
  phases/swing/y/mean_mm: 0.0409461756098307
  phases/swing/y/max_mm: 0.5172120908244382
  phases/swing/z/mean_mm: 0.09978010200761536
  phases/swing/z/max_mm: 0.6108956585113567
  phases/support/x/mean_mm: 0.17960734367006087
  phases/support/x/max_mm: 0.6355175143396008
  phases/support/y/mean_mm: 0.013403436656855153
  phases/support/y/max_mm: 0.33479643626224476
  phases/support/z/mean_mm: 0.07640859988060546
  phases/support/z/max_mm: 0.4752241483381159
  error_3d_mean_mm: 0.20172865686839786
  switches: 7.0
  energy_J: 34.02403674472327
  return: -24.23903590731299
  steps: 1150.0
  time_dynamic_s: 13.8352
  time_kinematic_s: 9.164800000000003
  time_dynamic_fraction: 0.6015304347826087
  time_kinematic_fraction: 0.39846956521739124
  reward_energy: -0.3402403674472326
  reward_switch: -0.7
  reward_termination: 0.0
  reward_tracking: -23.198795539865763
  error_3d_max_mm: 2.761479623212958
  return_std: 2.642479220319636
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller improved --scenario friction
    --trials 40 --grid-trials 40
  commit: 91d9b4afb7d8f904708a72441b1878b16fcc8316
