# PPO on Hexapod-v0 in 'gains' mode: an rl-zoo3 hyperparameter file, loaded unmodified by
#   python -m rl_zoo3.train --algo ppo --env Hexapod-v0 --gym-packages hexapod_env -conf train/configs/Hexapod-v0_gains_ppo.yaml
# and by train.train (one source of hyperparameters). rl-zoo3 reads only the entry under the
# env id; 'hexapod_train' holds train.train's evaluation and checkpoint settings.
# The callback zeroes the action layer at the start: the untrained agent is the built-in controller
# (action 0 = every gain at the variant's value; 9 factors shared by the six legs).
# Scenario of issue 9 item 5: rough ground (+-1.5 cm) and a 12 kg payload (the body's mass) on the
# torso, the default 20 s walk at 0.1 m/s (1050 agent steps per episode); --env-kwarg overrides it
# (e.g. terrain=flat payload_kg=0). Budget: at ~500 env steps/s per core under PPO, 1M steps is
# ~35 min; the evaluations (3 validation episodes of 1050 steps each, every 50k steps) add ~10 %.
Hexapod-v0:
  env_kwargs: {control_mode: gains, terrain: rough, payload_kg: 12.0}
  n_timesteps: 1000000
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
  policy_kwargs: "dict(activation_fn=nn.Tanh, net_arch=[128, 128], log_std_init=-1.5)"
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  callback: hexapod_env.train.callbacks.ZeroInitCallback
hexapod_train:
  eval_freq: 50000
  eval_episodes: 3
  checkpoint_freq: 50000
