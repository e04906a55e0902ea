format: hexapod_env/tuned-baseline/1
name: improved-copied
env_id: HexapodLeg-v1
env_kwargs:
  mount: rail
  payload_kg: 10.0
  terrain: rough
  force_noise_std: 0.5
  proximity_noise_std: 0.001
  variant: improved
  control_mode: gains
  gain_range: 8.0
gain_factors:
  position_kp: 7.040402339357795
  position_ki: 1.7628740378470422
  speed_kp: 1.883082001536585
  speed_ki: 6.242568165992417
  lambda1: 5.2654144387033
  lambda2: 7.02576583675709
  kv: 2.766402465280134
  k_switch: 7.4869830956111
  phi: 0.3883204324779108
search:
  sampler: copied
  trials: 0
validation: {}
provenance:
  command: python -m hexapod_env.eval.studies.independent_check --out docs/results/independent_check
  commit: 2fac070b0bf07f85eaf7c01d1a71704f38b25dea
