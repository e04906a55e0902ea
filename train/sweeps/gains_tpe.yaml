# Black-box tuning of the fixed controller: the 9 gain factors of the improved hybrid, held
# constant over the episode, on the README scenario (rail mount, 10 kg, rough ground, noisy
# sensors). Optuna TPE through Ray Tune, 100 trials x 3 training seeds, the best re-scored on 10
# validation seeds and written to <out>/tuned/gains_tpe.yaml (eval.evaluate --policy tuned:...).
#   python -m train.sweep --config train/sweeps/gains_tpe.yaml --out runs/gains_tpe
name: gains_tpe
trainable: gains
metric: return
mode: max
num_samples: 100
search: {algorithm: tpe, seed: 0}
train_seeds: [30000, 30001, 30002]
validation_seeds: {start: 31000, count: 10}
space:
  env_id: HexapodLeg-v1
  env_kwargs:
    variant: improved
    mount: rail
    payload_kg: 10
    terrain: rough
    force_noise_std: 0.5
    proximity_noise_std: 0.001
    gain_range: 8.0  # factors searched over [1/8, 8], wider than the gains action's default x4
  gain_factors: auto  # each factor log-uniform over [1 / gain_range, gain_range]
