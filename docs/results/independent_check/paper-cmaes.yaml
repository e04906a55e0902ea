format: hexapod_env/tuned-baseline/1
name: paper-cmaes
env_id: HexapodLeg-v1
env_kwargs:
  mount: rail
  payload_kg: 10.0
  terrain: rough
  force_noise_std: 0.5
  proximity_noise_std: 0.001
  variant: paper
  control_mode: gains
  gain_range: 8.0
gain_factors:
  position_kp: 7.5382241060811275
  position_ki: 6.126053680082747
  speed_kp: 2.231030414574536
  speed_ki: 0.28765673332132397
  lambda1: 4.43323543484376
  lambda2: 4.836000142079707
  kv: 7.303990358337094
  k_switch: 2.2863060305460263
  phi: 1.638495492360149
search:
  sampler: cmaes
  sampler_seed: 0
  trials: 100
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
  train_score: -128.411982624942
  engine: cmaes
validation:
  x/mean_mm: 0.3173188764776874
  z/mean_mm: 0.9288020230849108
  error_3d_mean_mm: 1.0396678550437535
  switches: 16.4
  energy_J: 1313.5828009987986
  return: -134.3376313400196
  steps: 1150.0
  reward_energy: -13.135828009987984
  reward_switch: -1.6400000000000001
  reward_termination: 0.0
  reward_tracking: -119.5618033300317
  error_3d_max_mm: 6.252029130040887
  contact/touchdowns: 1371.4
  contact/touchdown_peak_N: 741.6899348833929
  contact/touchdown_impulse_Ns: 9.087181619333109
  contact/support_force_mean_N: 125.25139863288871
  contact/support_force_std_N: 209.17296761016468
  contact/support_force_max_N: 740.4125092415834
  contact/support_load_error_N: 133.59121540570123
  contact/contact_breaks: 1357.3
  contact/airborne_fraction: 0.5486833333333333
  contact/swing_contact_fraction: 0.0024222222222222223
  contact/slip_mm: 7.8058086113433784
provenance:
  command: python -m hexapod_env.eval.studies.independent_check --out docs/results/independent_check
  commit: 2fac070b0bf07f85eaf7c01d1a71704f38b25dea
