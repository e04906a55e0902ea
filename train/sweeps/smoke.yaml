# The smallest sweep that runs end to end (the tests' and the docs' example): PPO in gains and
# switch modes, one training seed each, 2048 steps on short episodes (n_steps=1: homing and one
# step, 9 s), a held-out evaluation every 1024 steps; then eval.aggregate tests both models,
# the built-in controller on 20 test seeds. A minute or two on 2 cores.
#   python -m train.sweep --config train/sweeps/smoke.yaml --out runs/smoke
name: smoke
trainable: train
metric: return
mode: max
max_failures: 2
search: {algorithm: grid}
space:
  env_id: HexapodLeg-v1
  control_mode: {grid_search: [gains, switch]}
  algo: ppo
  seed: 1
  timesteps: 2048
  eval_freq: 1024
  eval_episodes: 1
  env_kwargs: {n_steps: 1}
  hyperparameters: {n_steps: 256, batch_size: 64, n_epochs: 2, checkpoint_freq: 1024}
aggregate: {episodes: 20, seed: 20000, reps: 1000}
