"""The paper's control laws and the hybrid controller that switches between them."""

from hexapod_env.controllers.gains import (
    GAIN_NAMES,
    ControllerGains,
    KinematicGains,
    SlidingModeGains,
)
from hexapod_env.controllers.hybrid import LAWS, VARIANTS, HybridController, JointReference

__all__ = [
    "GAIN_NAMES",
    "LAWS",
    "VARIANTS",
    "ControllerGains",
    "HybridController",
    "JointReference",
    "KinematicGains",
    "SlidingModeGains",
]
