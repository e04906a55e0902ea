"""hexapod_env: MuJoCo/Gymnasium testbed for the hybrid position/force leg controller.

``import hexapod_env`` registers the envs with Gymnasium: ``gymnasium.make("HexapodLeg-v2")`` (one
leg under the hybrid controller) or ``gymnasium.make("Hexapod-v1")`` (the six-legged robot
walking); the previous versions ``HexapodLeg-v1`` and ``Hexapod-v0`` stay registered.
"""

from hexapod_env.checkout_names import find_tool_packages_in_checkout
from hexapod_env.registration import ENV_IDS, PAPER_EPISODE_STEPS, register_envs

find_tool_packages_in_checkout(__file__)

__version__ = "0.1.0"

__all__ = ["ENV_IDS", "PAPER_EPISODE_STEPS", "register_envs"]

register_envs()
