# PPO on HexapodLeg-v1 in 'residual' mode: an rl-zoo3 hyperparameter file, loaded unmodified by
#   python -m rl_zoo3.train --algo ppo --env HexapodLeg-v1 --gym-packages hexapod_env -conf train/configs/HexapodLeg-v1_residual_ppo.yaml
# and by train.train (one source of hyperparameters). rl-zoo3 reads only the entry under the
# env id; 'hexapod_train' holds train.train's evaluation and checkpoint settings.
# The callback zeroes the action layer at the start: the untrained agent is the built-in controller.
HexapodLeg-v1:
  env_kwargs: {control_mode: residual}
  n_timesteps: 500000
  n_envs: 1
  policy: MlpPolicy
  n_steps: 2048
  batch_size: 256
  n_epochs: 10
  learning_rate: 0.0003
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  policy_kwargs: "dict(activation_fn=nn.Tanh, net_arch=[64, 64], log_std_init=-1.5)"
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  callback: hexapod_env.train.callbacks.ZeroInitCallback
hexapod_train:
  eval_freq: 50000
  eval_episodes: 3
  checkpoint_freq: 25000
