"""Classical baseline policies (SB3's predict protocol) for the project's envs, and trained
agents behind the same protocol (:mod:`baselines.models`, imported on first use: it needs
Stable-Baselines3 and torch)."""

from baselines.policies import (
    POLICIES,
    ConstantActionPolicy,
    DynamicOnlyPolicy,
    EnvPolicy,
    KinematicOnlyPolicy,
    PaperHybridPolicy,
    ThresholdSwitchPolicy,
    make_policy,
)

_MODELS = ("ALGORITHMS", "OFF_POLICY", "ModelPolicy", "load_trained_policy")

__all__ = [
    "ALGORITHMS",
    "OFF_POLICY",
    "POLICIES",
    "ConstantActionPolicy",
    "DynamicOnlyPolicy",
    "EnvPolicy",
    "KinematicOnlyPolicy",
    "ModelPolicy",
    "PaperHybridPolicy",
    "ThresholdSwitchPolicy",
    "load_trained_policy",
    "make_policy",
]


def __getattr__(name: str):
    if name in _MODELS:  # lazily: importing the baselines must not pull in torch
        from baselines import models

        return getattr(models, name)
    raise AttributeError(f"module 'baselines' has no attribute {name!r}")
