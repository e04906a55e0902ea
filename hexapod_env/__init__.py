"""hexapod_env: MuJoCo/Gymnasium testbed for the hybrid position/force leg controller.

``import hexapod_env`` registers the envs with Gymnasium: ``gymnasium.make("HexapodLeg-v1")``.
"""

from gymnasium.envs.registration import register, registry

__version__ = "0.1.0"

# the paper's experiment: homing 2 s + 3 steps of 7 s, at 50 Hz (frame_skip 20 x 1 ms)
PAPER_EPISODE_STEPS = 1150

ENV_IDS = ("HexapodLeg-v1",)

if "HexapodLeg-v1" not in registry:
    register(
        id="HexapodLeg-v1",
        entry_point="hexapod_env.envs.leg_v1:HexapodLegEnv",
        max_episode_steps=PAPER_EPISODE_STEPS,
    )
