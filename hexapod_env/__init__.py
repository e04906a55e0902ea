"""hexapod_env: MuJoCo/Gymnasium testbed for the hybrid position/force leg controller.

``import hexapod_env`` registers the envs with Gymnasium: ``gymnasium.make("HexapodLeg-v1")`` (one
leg under the hybrid controller) or ``gymnasium.make("Hexapod-v0")`` (the six-legged robot walking).
"""

from hexapod_env.registration import ENV_IDS, PAPER_EPISODE_STEPS, register_envs

__version__ = "0.1.0"

__all__ = ["ENV_IDS", "PAPER_EPISODE_STEPS", "register_envs"]

register_envs()
