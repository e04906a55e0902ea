# TD3 on HexapodLeg-v1 in 'gains' mode: an rl-zoo3 hyperparameter file, loaded unmodified by
#   python -m rl_zoo3.train --algo td3 --env HexapodLeg-v1 --gym-packages hexapod_env -conf train/configs/HexapodLeg-v1_gains_td3.yaml
# and by train.train (one source of hyperparameters). rl-zoo3 reads only the entry under the
# env id; 'hexapod_train' holds train.train's evaluation and checkpoint settings.
# The callback zeroes the action layer at the start: the untrained agent is the built-in controller.
HexapodLeg-v1:
  env_kwargs: {control_mode: gains}
  n_timesteps: 500000
  n_envs: 1
  policy: MlpPolicy
  learning_rate: 0.001
  buffer_size: 300000
  learning_starts: 5000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  noise_type: normal
  noise_std: 0.1
  policy_kwargs: "dict(net_arch=[128, 128])"
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  callback: hexapod_env.train.callbacks.ZeroInitCallback
hexapod_train:
  eval_freq: 50000
  eval_episodes: 3
  checkpoint_freq: 25000
