format: hexapod_env/tuned-baseline/1
name: improved-payload
env_id: HexapodLeg-v1
env_kwargs:
  gain_range: 8.0
  mount: rail
  payload_kg: 20.0
  variant: improved
  control_mode: gains
gain_factors:
  position_kp: 2.5859664533763116
  position_ki: 3.758032282388456
  speed_kp: 0.6776301105603846
  speed_ki: 0.17906800955064667
  lambda1: 5.398297866546106
  lambda2: 3.264221527802063
  kv: 1.7116810068735098
  k_switch: 0.5581125257763389
  phi: 2.553927260094117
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
  train_score: -62.631273675609236
  engine: ray.tune
validation:
  x/mean_mm: 0.27140681350219686
  x/max_mm: 1.6662505532944287
  y/mean_mm: 0.07138814720537846
  y/max_mm: 3.47620668305848
  z/mean_mm: 0.3197342065360095
  z/max_mm: 5.3920815000305655
  phases/homing/x/mean_mm: 0.2803511864585895
  phases/homing/x/max_mm: 1.6662505532944287
  phases/homing/y/mean_mm: 0.5449924708050898
  phases/homing/y/max_mm: 3.47620668305848
  phases/homing/z/mean_mm: 1.289597932896618
  phases/homing/z/max_mm: 5.3920815000305655
  phases/swing/x/mean_mm: 0.20071228823076653
  phases/swing/x/max_mm: 0.9798522135546495
  phases/swing/y/mean_mm: 0.06036535936846997
  phases/swing/y/max_mm: 1.6251389372079885
  phases/swing/z/mean_mm: 0.3040478116990231
  phases/swing/z/max_mm: 1.1858676053455586
  phases/support/x/mean_mm: 0.32293697862970416
  phases/support/x/max_mm: 1.0133938561482994
  phases/support/y/mean_mm: 0.0007211841497745984
  phases/support/y/max_mm: 0.05810411858419436
  phases/support/z/mean_mm: 0.16985504827031447
  phases/support/z/max_mm: 0.6059624137288999
  error_3d_mean_mm: 0.5140265716859849
  switches: 7.0
  energy_J: 89.84191251211655
  return: -60.71147486900942
  steps: 1150.0
  time_dynamic_s: 13.8171
  time_kinematic_s: 9.1829
  time_dynamic_fraction: 0.6007434782608695
  time_kinematic_fraction: 0.39925652173913045
  reward_energy: -0.8984191251211661
  reward_switch: -0.7
  reward_termination: 0.0
  reward_tracking: -59.11305574388825
  error_3d_max_mm: 5.462120358377474
  return_std: 4.549021612389408
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller improved --scenario payload
    --trials 40 --grid-trials 40
  commit: 91d9b4afb7d8f904708a72441b1878b16fcc8316
