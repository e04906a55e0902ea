"""The Gymnasium envs of the project (registered by ``import hexapod_env``)."""

from hexapod_env.envs.base import CONTROL_MODES, HybridControlEnv
from hexapod_env.envs.hexapod_v0 import HexapodEnv
from hexapod_env.envs.leg_v1 import HexapodLegEnv

__all__ = ["CONTROL_MODES", "HexapodEnv", "HexapodLegEnv", "HybridControlEnv"]
