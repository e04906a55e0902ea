"""The Stable-Baselines3 algorithms the training runs use, by their CLI names."""

from stable_baselines3 import PPO, SAC, TD3

__all__ = ["ALGORITHMS", "OFF_POLICY"]

ALGORITHMS = {"ppo": PPO, "sac": SAC, "td3": TD3}
OFF_POLICY = ("sac", "td3")  # algorithms with a replay buffer
