"""Registration of the project's envs with Gymnasium (``register_envs``, run on import).

The envs are registered without ``max_episode_steps``: each truncates itself where the
experiment ends (the end of its reference, or of its walk) for any ``frame_skip`` /
``n_steps`` / ``walk_time`` / gait kwargs, so Gymnasium adds no TimeLimit; a
``max_episode_steps`` passed to ``gymnasium.make`` still applies.
"""

from __future__ import annotations

from gymnasium.envs.registration import register, registry

__all__ = ["ENTRY_POINTS", "ENV_IDS", "PAPER_EPISODE_STEPS", "register_envs"]

# the paper's experiment: homing 2 s + 3 steps of 7 s, at 50 Hz (frame_skip 20 x 1 ms)
PAPER_EPISODE_STEPS = 1150

ENTRY_POINTS = {
    "HexapodLeg-v1": "hexapod_env.envs.leg_v1:HexapodLegEnv",
    "Hexapod-v0": "hexapod_env.envs.hexapod_v0:HexapodEnv",
}
ENV_IDS = tuple(ENTRY_POINTS)


def register_envs() -> None:
    """Register every id of :data:`ENV_IDS` that is not registered yet (idempotent)."""
    for env_id, entry_point in ENTRY_POINTS.items():
        if env_id not in registry:
            register(id=env_id, entry_point=entry_point)
