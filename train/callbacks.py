"""Callbacks named by import path in the hyperparameter files (rl-zoo3's ``callback:`` key).

``callback: hexapod_env.train.callbacks.ZeroInitCallback`` makes a fresh agent start *at* the
built-in controller in ``gains`` and ``residual`` modes (action 0 is the built-in controller there),
both under ``python -m rl_zoo3.train -conf <file>`` and under :mod:`hexapod_env.train.train`, which
reads the same files and accepts callbacks from this module only.
"""

from __future__ import annotations

import torch
from stable_baselines3.common.callbacks import BaseCallback

__all__ = ["ZeroInitCallback", "zero_last_layer"]


def zero_last_layer(model) -> None:
    """Zero the layer that outputs the action, so the deterministic action is 0 (PPO: the
    Gaussian's mean; SAC: mu before tanh; TD3: the actor's last linear before tanh, and its
    target's)."""
    policy = model.policy
    if hasattr(policy, "action_net"):  # PPO / A2C
        layers = [policy.action_net]
    elif hasattr(policy, "actor") and hasattr(policy.actor, "mu"):
        mu = policy.actor.mu
        layers = [m for m in mu.modules() if isinstance(m, torch.nn.Linear)][-1:]
        if hasattr(policy, "actor_target"):
            layers += [
                m for m in policy.actor_target.mu.modules() if isinstance(m, torch.nn.Linear)
            ][-1:]
    else:  # pragma: no cover - other algorithms
        raise ValueError(f"do not know how to zero the output layer of {type(policy).__name__}")
    with torch.no_grad():
        for layer in layers:
            layer.weight.zero_()
            layer.bias.zero_()


class ZeroInitCallback(BaseCallback):
    """Zero the action layer when training starts from scratch (``num_timesteps == 0``), so the
    untrained deterministic agent is the built-in controller; a continued run is left as is."""

    def apply(self, model) -> None:
        """Zero ``model``'s action layer if it has not trained yet."""
        if model.num_timesteps == 0:
            zero_last_layer(model)

    def _on_training_start(self) -> None:
        self.apply(self.model)

    def _on_step(self) -> bool:
        return True
