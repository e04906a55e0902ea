format: hexapod_env/tuned-baseline/1
name: improved-readme
env_id: HexapodLeg-v1
env_kwargs:
  force_noise_std: 0.5
  gain_range: 8.0
  mount: rail
  payload_kg: 10.0
  proximity_noise_std: 0.001
  terrain: rough
  variant: improved
  control_mode: gains
gain_factors:
  position_kp: 1.6657239297428106
  position_ki: 1.6584123883002881
  speed_kp: 2.725812555572175
  speed_ki: 0.5677995293776428
  lambda1: 6.384689306979764
  lambda2: 0.9219541527657021
  kv: 2.8458945013218053
  k_switch: 0.15268169081947258
  phi: 0.7334999420542614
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
  train_score: -75.48797978654325
  engine: ray.tune
validation:
  x/mean_mm: 0.28138348224491855
  x/max_mm: 8.388015170893521
  y/mean_mm: 0.04881196722596744
  y/max_mm: 4.683495018658253
  z/mean_mm: 0.2978642669059156
  z/max_mm: 14.110138158258456
  phases/homing/x/mean_mm: 0.18195759157488658
  phases/homing/x/max_mm: 8.388015170893521
  phases/homing/y/mean_mm: 0.20686991261966337
  phases/homing/y/max_mm: 4.683495018658253
  phases/homing/z/mean_mm: 0.6221128060253942
  phases/homing/z/max_mm: 6.0732106573360145
  phases/swing/x/mean_mm: 0.17110808729259935
  phases/swing/x/max_mm: 2.5951841198051104
  phases/swing/y/mean_mm: 0.04924335166703815
  phases/swing/y/max_mm: 2.759553595561422
  phases/swing/z/mean_mm: 0.2864868268238964
  phases/swing/z/max_mm: 5.01337410130942
  phases/support/x/mean_mm: 0.3806610102374967
  phases/support/x/max_mm: 3.4025013088880285
  phases/support/y/mean_mm: 0.022145437996215107
  phases/support/y/max_mm: 0.3507742972630866
  phases/support/z/mean_mm: 0.2523559237808502
  phases/support/z/max_mm: 14.110138158258456
  error_3d_mean_mm: 0.49307499382128556
  switches: 12.6
  energy_J: 58.72019003816727
  return: -58.5508261898295
  steps: 1150.0
  time_dynamic_s: 13.165200000000002
  time_kinematic_s: 9.834800000000001
  time_dynamic_fraction: 0.5724
  time_kinematic_fraction: 0.4276
  reward_energy: -0.5872019003816726
  reward_switch: -1.2600000000000002
  reward_termination: 0.0
  reward_tracking: -56.70362428944785
  error_3d_max_mm: 14.230576581058456
  return_std: 26.01093709301175
  diverged_episodes: 0.0
provenance:
  command: python -m train.tune_baselines --controller improved --scenario readme
    --trials 40 --grid-trials 40
  commit: 98b9f23d3842b63d0e3be1d415841310488655ad
