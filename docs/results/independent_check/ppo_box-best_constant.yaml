format: hexapod_env/tuned-baseline/1
name: ppo_box-best_constant
env_id: HexapodLeg-v1
env_kwargs:
  mount: rail
  payload_kg: 10
  terrain: rough
  force_noise_std: 0.5
  proximity_noise_std: 0.001
  control_mode: gains
  gain_range: 4.0
gain_factors:
  position_kp: 4.0
  position_ki: 4.0
  speed_kp: 4.0
  speed_ki: 4.0
  lambda1: 4.0
  lambda2: 4.0
  kv: 4.0
  k_switch: 4.0
  phi: 1.0
search:
  sampler: cmaes
  sampler_seed: 0
  trials: 60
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
  train_score: -184.582760571813
  engine: cmaes
validation:
  x/mean_mm: 0.5014610344776618
  z/mean_mm: 1.3863108241059892
  error_3d_mean_mm: 1.5972456762011287
  switches: 15.6
  energy_J: 43.77779569630557
  return: -185.68103072009282
  steps: 1150.0
  reward_energy: -0.43777795696305566
  reward_switch: -1.56
  reward_termination: 0.0
  reward_tracking: -183.68325276312967
  error_3d_max_mm: 8.721417638681588
  contact/touchdowns: 13.2
  contact/touchdown_peak_N: 213.72497231118206
  contact/touchdown_impulse_Ns: 7.576128073130398
  contact/support_force_mean_N: 124.6062333234809
  contact/support_force_std_N: 21.115506114524
  contact/support_force_max_N: 237.42348108583354
  contact/support_load_error_N: 5.627825224400906
  contact/contact_breaks: 8.4
  contact/airborne_fraction: 0.027466666666666667
  contact/swing_contact_fraction: 0.005644444444444443
  contact/slip_mm: 13.935120629345624
provenance:
  command: python -m hexapod_env.eval.studies.independent_check --out docs/results/independent_check
  commit: 2fac070b0bf07f85eaf7c01d1a71704f38b25dea
