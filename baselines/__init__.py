"""Classical baseline policies (SB3's predict protocol) for the project's envs, and trained
agents behind the same protocol (:mod:`hexapod_env.baselines.models`, imported on first use: it
needs Stable-Baselines3 and torch). Installed as ``hexapod_env.baselines``."""

from hexapod_env.checkout_names import alias_checkout_package

alias_checkout_package(__name__)

# ruff: noqa: E402 (the alias comes first)

from hexapod_env.baselines.policies import (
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
        from hexapod_env.baselines import models

        return getattr(models, name)
    raise AttributeError(f"module 'hexapod_env.baselines' has no attribute {name!r}")
