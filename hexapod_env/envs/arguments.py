"""The settings every env takes, declared once: the built-in controller, the action, the
camera (:mod:`hexapod_env.settings`), and by name with the tracking task's reward settings
(:data:`SETTINGS`), for the envs' ``ARGUMENT_LAYOUT``."""

from __future__ import annotations

from hexapod_env.controllers import LAWS
from hexapod_env.decision.dsmt import RULES
from hexapod_env.envs.tasks import TrackingTask
from hexapod_env.settings import Choice, Flag, Int, Number, Setting, Settings, Unchecked
from hexapod_env.simulation import SIM_BACKENDS

__all__ = ["CONTROL_MODES", "ENV_SETTINGS", "POLICY_OBSERVATIONS", "SETTINGS"]

CONTROL_MODES = ("gains", "residual", "switch", "torque")
# what the policy's observation holds (docs/observation.md)
POLICY_OBSERVATIONS = ("full", "proprioceptive")

# the settings every env takes (the built-in controller, the action, the camera),
# declared once; an env places them in its ARGUMENT_LAYOUT and may give them its own default
# or a note (Setting.but)
ENV_SETTINGS = Settings(
    (
        Setting(
            "control_mode",
            "gains",
            "what the action does (see Action Space)",
            Choice(CONTROL_MODES),
            group="action",
        ),
        Setting(
            "variant",
            "paper",
            'built-in controller: `"paper"` (hard switch) or `"improved"` (bumpless)',
            Choice(("paper", "improved")),
            group="controller",
        ),
        Setting(
            "switching_rule",
            "dsm_classic",
            "the DSmT combination rule of the built-in decision",
            Choice(RULES),
            group="controller",
        ),
        Setting(
            "law",
            "decide",
            '`"decide"` (the DSmT decision), or a law forced at every tick: `"kinematic"`, '
            '`"dynamic"` or `"threshold"` (dynamic while the foot force exceeds X), with the '
            "improved variant's integrator handling (`gains` / `residual` only); `decided_law` "
            "still reports the decision",
            Choice(LAWS),
            group="controller",
        ),
        Setting(
            "contradiction_delay",
            0.02,
            "how long a DSmT contradiction must last before the switch to the dynamic law",
            Number(),
            "s",
            "controller",
        ),
        Setting(
            "frame_skip",
            20,
            "physics ticks (1 ms) per agent step, at most the episode's ticks",
            Int(1),
            "ticks",
            "controller",
        ),
        Setting(
            "gain_range",
            4.0,
            '`"gains"`: a = +-1 scales a gain by `gain_range` or 1 / `gain_range`',
            Number(1.0, True),
            group="action",
        ),
        Setting(
            "residual_fraction",
            0.2,
            '`"residual"`: a = +-1 adds +- this fraction of the torque limit',
            Number(0.0, True),
            group="action",
        ),
        Setting(
            "observe_last_action",
            True,
            "the action as the env applied it (clipped to [-1, 1]) at the end of the "
            "observation (`last_action`, zeros after a reset)",
            Flag(),
            group="observation",
        ),
        Setting(
            "policy_observation",
            "full",
            '`"full"`: every entry of the observation; `"proprioceptive"`: without the '
            "privileged ones (what only a simulator knows: `env.observation_groups`, "
            "docs/observation.md)",
            Choice(POLICY_OBSERVATIONS),
            group="observation",
        ),
        Setting(
            "privileged_info",
            True,
            '`info["privileged_observation"]` at every step and reset: what only a simulator '
            "knows (true body velocity and height, contact forces, terrain heights around the "
            "feet: `env.privileged_observation_structure`), for an asymmetric critic",
            Flag(),
            group="observation",
        ),
        Setting(
            "backend",
            "numba",
            '`"numba"` (the compiled loop and controller) or `"python"` (the Python loop '
            'with the numpy reference controller, ~100x slower; `"numpy"` is a synonym); the '
            "two agree to float rounding",
            Choice(SIM_BACKENDS),
            group="controller",
        ),
        Setting(
            "camera_name",
            "side",
            'the camera rendered: one of the model\'s (`"side"`, `"perspective"`), or None '
            "(the free camera); as in Gymnasium's `MujocoEnv`, a `camera_id` or a "
            "`default_camera_config` given without it selects that camera or the free one",
            Unchecked("str | None", "a camera of the model, or None"),
            group="render",
        ),
        Setting(
            "default_camera_config",
            None,
            "the free camera's `MujocoEnv` configuration (`distance`, `azimuth`, `elevation`, "
            "`lookat`, `trackbodyid`, ...)",
            Unchecked("dict | None", "None or a dict"),
            group="render",
        ),
    )
)
SETTINGS = ENV_SETTINGS + TrackingTask.SETTINGS  # by name, for the envs' layouts
