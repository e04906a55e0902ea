# PPO on HexapodLeg-v1 in "residual" mode (rl-zoo3 style: SB3 keyword arguments plus our keys).
# zero_init: start at the paper's controller (action 0 is the built-in controller); normalize: VecNormalize obs and reward.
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
policy_kwargs:
  net_arch: [64, 64]
  activation_fn: Tanh
  log_std_init: -1.5
normalize: true
zero_init: true
eval_freq: 50000
eval_episodes: 3
checkpoint_freq: 25000
