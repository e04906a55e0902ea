format: hexapod_env/tuned-baseline/1
name: paper-payload
env_id: HexapodLeg-v1
env_kwargs:
  gain_range: 8.0
  mount: rail
  payload_kg: 20.0
  variant: paper
  control_mode: gains
gain_factors:
  position_kp: 7.358720238147377
  position_ki: 0.2738365866905746
  speed_kp: 2.427354657456633
  speed_ki: 0.12914256514770536
  lambda1: 6.749220148730228
  lambda2: 1.1315193633426228
  kv: 4.613989124239547
  k_switch: 0.16373907112774508
  phi: 4.657796748522177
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
  train_score: -255.2283789147984
  engine: ray.tune
validation:
  x/mean_mm: 1.1181843224671137
  x/max_mm: 4.2375583941099695
  y/mean_mm: 0.013789507833559464
  y/max_mm: 0.6702110317965109
  z/mean_mm: 1.6371764943237366
  z/max_mm: 7.061987859404484
  phases/homing/x/mean_mm: 0.5167934760585383
  phases/homing/x/max_mm: 2.2577372406082095
  phases/homing/y/mean_mm: 0.1579945097470566
  phases/homing/y/max_mm: 0.6702110317965109
  phases/homing/z/mean_mm: 2.428046503676117
  phases/homing/z/max_mm: 7.061987859404484
  phases/swing/x/mean_mm: 0.75484746278163
  phases/swing/x/max_mm: 4.2375583941099695
  phases/swing/y/mean_mm: 0.00012996195904475282
  phases/swing/y/max_mm: 0.11795228768629464
  phases/swing/z/mean_mm: 2.578014429789058
  phases/swing/z/max_mm: 5.582603435480893
  phases/support/x/mean_mm: 1.4909187749659893
  phases/support/x/max_mm: 3.586754980839074
  phases/support/y/mean_mm: 2.538626410249878e-10
  phases/support/y/max_mm: 2.8299358297323787e-08
  phases/support/z/mean_mm: 0.799736374499349
  phases/support/z/max_mm: 2.1206090911967124
  error_3d_mean_mm: 2.1951782131832105
  switches: 19.0
  energy_J: 48.4677618679761
  return: -254.8301721347488
  steps: 1150.0
  time_dynamic_s: 12.221999999999998
  time_kinematic_s: 10.778000000000002
  time_dynamic_fraction: 0.5313913043478261
  time_kinematic_fraction: 0.4686086956521739
  reward_energy: -0.48467761867976067
  reward_switch: -1.9000000000000008
  reward_termination: 0.0
  reward_tracking: -252.44549451606935
  error_3d_max_mm: 7.118355664117608
  return_std: 0.6443624650788514
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller paper --scenario payload --trials
    40 --grid-trials 40
  commit: 91d9b4afb7d8f904708a72441b1878b16fcc8316
