"""Classical baseline policies (SB3's predict protocol) for the project's envs."""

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

__all__ = [
    "POLICIES",
    "ConstantActionPolicy",
    "DynamicOnlyPolicy",
    "EnvPolicy",
    "KinematicOnlyPolicy",
    "PaperHybridPolicy",
    "ThresholdSwitchPolicy",
    "make_policy",
]
