format: hexapod_env/tuned-baseline/1
name: paper-rough
env_id: HexapodLeg-v1
env_kwargs:
  gain_range: 8.0
  mount: rail
  payload_kg: 10.0
  terrain: rough
  variant: paper
  control_mode: gains
gain_factors:
  position_kp: 6.2595188668219235
  position_ki: 2.360272732430115
  speed_kp: 1.0489503257559325
  speed_ki: 0.1291490862563926
  lambda1: 6.718968586058789
  lambda2: 3.154713732969105
  kv: 5.0228692208071575
  k_switch: 0.22590585994345355
  phi: 4.519786848570195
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
  train_score: -190.4883469371429
  engine: ray.tune
validation:
  x/mean_mm: 0.6033711058634565
  x/max_mm: 4.5513522334044705
  y/mean_mm: 0.019329193659310233
  y/max_mm: 0.6099753029173275
  z/mean_mm: 1.4163060522862625
  z/max_mm: 9.908700437735618
  phases/homing/x/mean_mm: 0.8859753089922355
  phases/homing/x/max_mm: 4.5513522334044705
  phases/homing/y/mean_mm: 0.14963817384506103
  phases/homing/y/max_mm: 0.6099753029173275
  phases/homing/z/mean_mm: 2.960086224919571
  phases/homing/z/max_mm: 7.687646016552696
  phases/swing/x/mean_mm: 0.7841255868346809
  phases/swing/x/max_mm: 4.215060662305204
  phases/swing/y/mean_mm: 0.005655543342063324
  phases/swing/y/max_mm: 0.22813191089093837
  phases/swing/z/mean_mm: 2.6909951442918865
  phases/swing/z/max_mm: 9.908700437735618
  phases/support/x/mean_mm: 0.420704544613575
  phases/support/x/max_mm: 3.6435500375648076
  phases/support/y/mean_mm: 0.007866268032953611
  phases/support/y/max_mm: 0.16504206345940348
  phases/support/z/mean_mm: 0.20299253784315976
  phases/support/z/max_mm: 3.0083277134020925
  error_3d_mean_mm: 1.6510054477229605
  switches: 12.6
  energy_J: 44.68890979606167
  return: -191.572515586101
  steps: 1150.0
  time_dynamic_s: 12.1731
  time_kinematic_s: 10.8269
  time_dynamic_fraction: 0.5292652173913043
  time_kinematic_fraction: 0.47073478260869567
  reward_energy: -0.44688909796061643
  reward_switch: -1.2600000000000002
  reward_termination: 0.0
  reward_tracking: -189.86562648814038
  error_3d_max_mm: 9.94964823009881
  return_std: 6.48125813588393
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller paper --scenario rough --trials
    40 --grid-trials 40
  commit: 91d9b4afb7d8f904708a72441b1878b16fcc8316
