format: hexapod_env/tuned-baseline/1
name: kinematic-rough
env_id: HexapodLeg-v1
env_kwargs:
  gain_range: 8.0
  law: kinematic
  mount: rail
  payload_kg: 10.0
  terrain: rough
  variant: improved
  control_mode: gains
gain_factors:
  position_kp: 7.040402339357795
  position_ki: 1.7628740378470422
  speed_kp: 1.883082001536585
  speed_ki: 6.242568165992417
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
  train_score: -57.30809176970404
  engine: ray.tune
validation:
  x/mean_mm: 0.13044546780805943
  x/max_mm: 7.293452304400539
  y/mean_mm: 0.07242120163679416
  y/max_mm: 5.878248586465384
  z/mean_mm: 0.42789664280811035
  z/max_mm: 6.373019890455023
  phases/homing/x/mean_mm: 0.05816476609110756
  phases/homing/x/max_mm: 5.083683672933715
  phases/homing/y/mean_mm: 0.12674557884769802
  phases/homing/y/max_mm: 5.878248586465384
  phases/homing/z/mean_mm: 0.10965507542929684
  phases/homing/z/max_mm: 4.181884526069712
  phases/swing/x/mean_mm: 0.09603950227989541
  phases/swing/x/max_mm: 7.293452304400539
  phases/swing/y/mean_mm: 0.03601264317358481
  phases/swing/y/max_mm: 0.9247879244550022
  phases/swing/z/mean_mm: 0.25993112453020706
  phases/swing/z/max_mm: 6.373019890455023
  phases/support/x/mean_mm: 0.16829672557367442
  phases/support/x/max_mm: 4.01073007518743
  phases/support/y/mean_mm: 0.09067355761571723
  phases/support/y/max_mm: 1.159737697149488
  phases/support/z/mean_mm: 0.60691104274634
  phases/support/z/max_mm: 6.334183834780127
  error_3d_mean_mm: 0.49634467878300115
  switches: 0.0
  energy_J: 47.492605518067684
  return: -57.55456411522581
  steps: 1150.0
  time_dynamic_s: 0.0
  time_kinematic_s: 23.0
  time_dynamic_fraction: 0.0
  time_kinematic_fraction: 1.0
  reward_energy: -0.47492605518067676
  reward_switch: 0.0
  reward_termination: 0.0
  reward_tracking: -57.07963806004515
  error_3d_max_mm: 8.070962073554549
  return_std: 5.168436944387484
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller kinematic --scenario rough
    --trials 40 --grid-trials 40
  commit: 91d9b4afb7d8f904708a72441b1878b16fcc8316
