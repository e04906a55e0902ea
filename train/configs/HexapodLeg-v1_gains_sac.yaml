# SAC on HexapodLeg-v1 in "gains" mode (rl-zoo3 style: SB3 keyword arguments plus our keys).
# zero_init: the deterministic policy starts at the paper's controller (action 0 is the built-in controller).
n_envs: 1
policy: MlpPolicy
learning_rate: 0.0003
buffer_size: 300000
learning_starts: 5000
batch_size: 256
tau: 0.005
gamma: 0.99
train_freq: 1
gradient_steps: 1
ent_coef: auto
policy_kwargs:
  net_arch: [128, 128]
  log_std_init: -1.5
normalize: true
zero_init: true
eval_freq: 50000
eval_episodes: 3
checkpoint_freq: 25000
