format: hexapod_env/tuned-baseline/1
name: paper-cmaes-40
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
  position_kp: 6.475413580517194
  position_ki: 3.722042952810218
  speed_kp: 4.396382816656139
  speed_ki: 4.068865928999758
  lambda1: 2.370038376876997
  lambda2: 4.447906736671411
  kv: 1.006169764167925
  k_switch: 5.8701443122695665
  phi: 1.4658481625303372
search:
  sampler: cmaes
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
  train_score: -221.81032631370022
  engine: cmaes
validation:
  x/mean_mm: 0.9872036169969073
  z/mean_mm: 1.2897713370182182
  error_3d_mean_mm: 1.8621936243873982
  switches: 11.0
  energy_J: 49.45071501302082
  return: -215.74677395468106
  steps: 1150.0
  reward_energy: -0.49450715013020813
  reward_switch: -1.1
  reward_termination: 0.0
  reward_tracking: -214.15226680455083
  error_3d_max_mm: 28.598268577611645
  contact/touchdowns: 22.2
  contact/touchdown_peak_N: 143.11730597916434
  contact/touchdown_impulse_Ns: 5.085855117660225
  contact/support_force_mean_N: 124.67374623366743
  contact/support_force_std_N: 21.019895147403904
  contact/support_force_max_N: 175.0254832592102
  contact/support_load_error_N: 6.3410334580827294
  contact/contact_breaks: 10.9
  contact/airborne_fraction: 0.025458333333333333
  contact/swing_contact_fraction: 0.009388888888888888
  contact/slip_mm: 24.326841957099674
provenance:
  command: python -m hexapod_env.eval.studies.independent_check --out docs/results/independent_check
  commit: 2fac070b0bf07f85eaf7c01d1a71704f38b25dea
