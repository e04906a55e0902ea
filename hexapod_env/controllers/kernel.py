"""Old path of the compiled code, now :mod:`hexapod_env.compiled` (one file per job).

Kept for one release: every public name the old module had (the compiled controller tick, the
body layer's ``body_row``, the world loop ``simulate``, ``leg_observation``, their constants and
the column offsets of :mod:`hexapod_env.layout`) is the same object here as at its new home:

* :mod:`hexapod_env.compiled.controller_tick`: ``controller_tick``, ``make_config``,
  ``reset_state``, ``LAWS``, ``MODE_*``, ``FORCED_THRESHOLD``, ``FEED_FORWARD_*``;
* :mod:`hexapod_env.compiled.body_layer`: ``body_row``;
* :mod:`hexapod_env.compiled.world_loop`: ``simulate``, ``mj_step_function``, ``STATUS_*``;
* :mod:`hexapod_env.compiled.observation`: ``leg_observation``;
* :mod:`hexapod_env.layout`: the column offsets (``S_*``, ``R_*``, ``L_*``, ``WORK_SIZE``, ...).
"""

from __future__ import annotations

import warnings

from hexapod_env import layout as _layout
from hexapod_env.compiled.body_layer import body_row
from hexapod_env.compiled.controller_tick import (
    FEED_FORWARD_MEASURED,
    FEED_FORWARD_NONE,
    FEED_FORWARD_PLAN,
    FORCED_THRESHOLD,
    LAWS,
    MODE_BLEND,
    MODE_DECIDE,
    MODE_TORQUE,
    controller_tick,
    make_config,
    reset_state,
)
from hexapod_env.compiled.observation import leg_observation
from hexapod_env.compiled.world_loop import (
    STATUS_NONFINITE,
    STATUS_OK,
    STATUS_WARNING,
    mj_step_function,
    simulate,
)

__all__ = [
    "FEED_FORWARD_MEASURED",
    "FEED_FORWARD_NONE",
    "FEED_FORWARD_PLAN",
    "FORCED_THRESHOLD",
    "LAWS",
    "MODE_BLEND",
    "MODE_DECIDE",
    "MODE_TORQUE",
    "STATUS_NONFINITE",
    "STATUS_OK",
    "STATUS_WARNING",
    "body_row",
    "controller_tick",
    "leg_observation",
    "make_config",
    "mj_step_function",
    "reset_state",
    "simulate",
]

LAYOUT_NAMES = tuple(
    name
    for name, value in vars(_layout).items()
    if name.isupper() and isinstance(value, int) and name != "FINGERPRINT"
)
"""The column offsets and sizes of :mod:`hexapod_env.layout` this old path re-exports."""
globals().update({name: getattr(_layout, name) for name in LAYOUT_NAMES})

warnings.warn(
    "hexapod_env.controllers.kernel moved to hexapod_env.compiled (controller_tick, "
    "body_layer, world_loop, observation) and hexapod_env.layout; import from there (the "
    "old path works for one release)",
    DeprecationWarning,
    stacklevel=2,
)
