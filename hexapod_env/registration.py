"""Registration of the project's envs with Gymnasium (``register_envs``, run on import).

Two versions of each env are registered (:data:`VERSIONS`): the current one (HexapodLeg-v2,
Hexapod-v1) is the env class with its defaults; the previous one (HexapodLeg-v1, Hexapod-v0)
is the same class with :data:`PREVIOUS_BEHAVIOUR` (registered kwargs that restore, bit for bit,
what that version did), kept while the tuned files and kept models that name it are redone. A
kwarg passed to ``gymnasium.make`` overrides a registered one. Each env's docstring has the
Version History.

The envs are registered without ``max_episode_steps``: each truncates itself where the
experiment ends (the end of its reference, or of its walk) for any ``frame_skip`` /
``n_steps`` / ``walk_time`` / gait kwargs, so Gymnasium adds no TimeLimit; a
``max_episode_steps`` passed to ``gymnasium.make`` still applies.
"""

from __future__ import annotations

from gymnasium.envs.registration import register, registry

__all__ = [
    "CURRENT_VERSION",
    "ENTRY_POINTS",
    "ENV_IDS",
    "PAPER_EPISODE_STEPS",
    "PREVIOUS_BEHAVIOUR",
    "VERSIONS",
    "register_envs",
]

# the paper's experiment: homing 2 s + 3 steps of 7 s, at 50 Hz (frame_skip 20 x 1 ms)
PAPER_EPISODE_STEPS = 1150

LEG_ENTRY_POINT = "hexapod_env.envs.leg_v1:HexapodLegEnv"
HEXAPOD_ENTRY_POINT = "hexapod_env.envs.hexapod_v0:HexapodEnv"

# previous id -> the kwargs that give the env class that version's behaviour. A behaviour
# change of the current version is a kwarg whose default is the new behaviour; its previous
# value goes here (tests/test_versions.py: each is a real kwarg, its value differs from the
# default, and the Version History names it)
PREVIOUS_BEHAVIOUR: dict[str, dict] = {
    "HexapodLeg-v1": {
        "contact_weight": 0.0,
        "shank_collision": False,
        # the observation (issue 24): no last action, no privileged vector in info
        "observe_last_action": False,
        "privileged_info": False,
    },
    "Hexapod-v0": {
        "contact_weight": 0.0,
        # the body layer (issue 19): feet under the hips, the load balanced about the torso
        # origin, per-axis command ramps, the stroke-length check only
        "foothold_offset": 0.0,
        "load_share_com": "origin",
        "command_ramp": "axes",
        "command_check": "stroke",
        # the paper variant's kinematic law without the reference's joint speed fed forward
        "kinematic_feed_forward": None,
        # the smooth swing's symmetric lift, skimming the ground before touchdown
        "lift_profile": "symmetric",
        # the paper swing's constant speed from lift-off to touchdown (velocity jumps at both)
        "swing_blend": 0.0,
        # on a zero command, stepping in place rather than standing on six feet
        "stand_still": False,
        # the legs' position loops alone split the weight among the feet on the ground
        "stance_force_loop": False,
        # the strokes of the plan alone, no twist tracking on leg odometry
        "velocity_feedback": False,
        # the improved variant's measured-force feed-forward (VARIANT_DEFAULTS_V0), feet that
        # land on the plan's flat ground on every terrain
        "variant_defaults": "v0",
        "landing": "plan",
        # physics that cannot be cheated (issue 19 item 4): no shank collision, the torso's
        # height in world z, no episode end on unphysical states
        "shank_collision": False,
        "height_reference": "world",
        "joint_range_tolerance": None,
        "max_impact_rate": None,
        "max_glide": None,
        # the observation (issue 24): no last action, no privileged vector in info
        "observe_last_action": False,
        "privileged_info": False,
    },
}

# id -> (entry point, registered kwargs), current versions first
VERSIONS: dict[str, tuple[str, dict]] = {
    "HexapodLeg-v2": (LEG_ENTRY_POINT, {}),
    "Hexapod-v1": (HEXAPOD_ENTRY_POINT, {}),
    "HexapodLeg-v1": (LEG_ENTRY_POINT, PREVIOUS_BEHAVIOUR["HexapodLeg-v1"]),
    "Hexapod-v0": (HEXAPOD_ENTRY_POINT, PREVIOUS_BEHAVIOUR["Hexapod-v0"]),
}
ENTRY_POINTS = {env_id: entry for env_id, (entry, _) in VERSIONS.items()}
ENV_IDS = tuple(VERSIONS)
# the current version of each env, by entry point
CURRENT_VERSION = {"leg": "HexapodLeg-v2", "hexapod": "Hexapod-v1"}


def register_envs() -> None:
    """Register every id of :data:`ENV_IDS` that is not registered yet (idempotent)."""
    for env_id, (entry_point, kwargs) in VERSIONS.items():
        if env_id not in registry:
            register(id=env_id, entry_point=entry_point, kwargs=dict(kwargs))
