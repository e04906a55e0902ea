# Learning compared fairly: PPO in gains and switch modes x 5 training seeds on the README
# scenario (rail mount, 10 kg payload, rough ground, force noise 0.5 N, proximity noise 1 mm),
# 600k steps per run (the learning curves flatten by 0.5-0.7M). Then eval.aggregate tests every
# model on 20 test seeds (20000-20019, never used for training or model selection) beside the
# built-in controller; add a tuned baseline with
#   python -m eval.aggregate runs/ppo_seeds --tuned runs/gains_tpe/tuned/gains_tpe.yaml
#   python -m train.sweep --config train/sweeps/ppo_seeds.yaml --out runs/ppo_seeds
# 10 trials, two at a time on 2 cores: about an hour (600k steps take ~12 min of one core).
name: ppo_seeds
trainable: train
metric: return
mode: max
max_failures: 3
search: {algorithm: grid}
space:
  env_id: HexapodLeg-v1
  control_mode: {grid_search: [gains, switch]}
  algo: ppo
  seed: {grid_search: [1, 2, 3, 4, 5]}
  timesteps: 600000
  eval_freq: 50000
  eval_episodes: 3
  env_kwargs:
    mount: rail
    payload_kg: 10
    terrain: rough
    force_noise_std: 0.5
    proximity_noise_std: 0.001
aggregate: {episodes: 20, seed: 20000}
