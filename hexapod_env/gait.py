"""The hexapod's walk: gait patterns (tripod, wave, ripple) and :class:`WalkParams`.

Why a body layer: tracking six per-leg foot references, each in its own leg frame, does not make
a free-floating body walk (issue 9): with the single-leg reference copied six times the feet of
the two tripods push the ground at different speeds (one tripod strokes while the other stands
still on its touchdown dwell), nothing keeps the torso level, and no leg knows the share of the
weight it carries. So the feet are planned in the *body* frame, where "walking at speed v" has
one meaning for every leg: a support foot is a point fixed on the ground, so in the body frame it
moves backward at the body's speed (and turns about the body at minus the yaw rate); a swing
foot returns ahead with a lift.

**Cycle phase** of a leg in [0, 1): 0 at lift-off; swing on [0, 1 - duty), support on
[1 - duty, 1). Leg i's phase is ``(t / period + offset_i) mod 1`` (:func:`gait_phase_offsets`).

The body layer, one module per piece (all pure numpy but the compiled plan):

* this module: the gait patterns and :class:`WalkParams`, what the body is made to do;
* :mod:`hexapod_env.body_frames`: body and leg frames, hips, attitude and height estimates, the
  motion of a ground point in the body frame;
* :mod:`hexapod_env.gait_generator`: :class:`~hexapod_env.gait_generator.GaitGenerator`, the
  foot references (position, velocity, acceleration) in the body frame and in each leg's frame,
  the stance flags and a per-leg load weight that ramps in after touchdown and out before
  lift-off, stepped tick by tick;
* :mod:`hexapod_env.posture`: the PI on body height and roll/pitch that shifts the feet along
  each leg's z;
* :mod:`hexapod_env.load_sharing`: the weight (body, legs and payload) and its share on each
  support foot;
* :mod:`hexapod_env.body_plan`: :func:`~hexapod_env.body_plan.plan_walk`, the whole episode's
  plan at once (compiled: :mod:`hexapod_env.compiled.walk_plan`).

Their names stay importable from here (``from hexapod_env.gait import plan_walk``), for one
release.
"""

from __future__ import annotations

import importlib
import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from hexapod_env.robot import GROUND_Z

__all__ = [  # and, for one release, the names that moved out (see _MOVED below)
    "COMMAND_RAMPS",
    "DEFAULT_DUTY_FACTOR",
    "DEFAULT_PERIOD",
    "FOOTHOLD_SIGNS",
    "GAITS",
    "GAIT_SHAPES",
    "LIFT_PROFILES",
    "MIN_DUTY_FACTOR",
    "SWING_FREEZE",
    "WalkParams",
    "gait_phase_offsets",
]

GAITS = ("tripod", "wave", "ripple")
GAIT_SHAPES = ("paper", "smooth")
LIFT_PROFILES = ("symmetric", "steep_landing")
"""The lift of a ``"smooth"`` swing over its progress s in [0, 1] (1 at the top):
``"symmetric"`` ``64 s^3 (1 - s)^3`` (C2 at both ends, the top at mid-swing; the foot spends
the last 30 ms of a 0.8 s swing within 0.3 mm of the ground, so a ground a millimetre off the
plan is grazed, left and touched again), ``"steep_landing"`` ``s^3 (1 - s)^2 / 0.03456`` (the
top at 60 % of the swing, the foot still arriving with no vertical speed but 3 mm up 30 ms
before touchdown: it lands once, at the planned time). See :func:`lift_bump`."""
COMMAND_RAMPS = ("axes", "line")
"""How the planned body twist approaches a new command: ``"axes"`` each of (vx, vy, yaw rate)
at its own acceleration limit (the components arrive at different times), ``"line"`` along the
straight line to the command (they arrive together: the ramp between two feasible commands stays
on the segment joining them, inside a convex feasible set)."""
FOOTHOLD_SIGNS = (1.0, 1.0, -1.0, -1.0, -1.0, -1.0)
"""Direction (body x) of each leg's foothold offset, :data:`LEG_NAMES` order: the front feet
ahead of their hips, the middle and rear feet behind theirs (``WalkParams.foothold_offset``)."""
MIN_DUTY_FACTOR = {"tripod": 0.5, "ripple": 2.0 / 3.0, "wave": 5.0 / 6.0}
"""Smallest duty factor at which the gait never has two legs of one support group in the air at
once (tripod: three feet down; ripple: four; wave: five)."""
DEFAULT_DUTY_FACTOR = {"tripod": 0.6, "ripple": 0.75, "wave": 0.875}
"""Default duty factors: the minimum plus some overlap, so the load passes from one support
group to the next while both are on the ground."""
DEFAULT_PERIOD = {"tripod": 2.0, "ripple": 3.0, "wave": 4.0}
"""Default step periods, s: swings of 0.8 s (tripod), 0.75 s (ripple) and 0.5 s (wave), so the
feet of the slower gaits do not have to return a longer stride in a shorter swing."""
SWING_FREEZE = 0.2
"""Last fraction of a swing over which the touchdown point is no longer replanned."""

# lift-off order within a cycle, as fractions of the period, per leg in LEG_NAMES order
_LIFT_OFF = {
    # two alternating tripods: {front_left, middle_right, rear_left} and the other three
    "tripod": (0.0, 0.5, 0.5, 0.0, 0.0, 0.5),
    # one leg at a time, back to front, left side then right side
    "wave": (2 / 6, 5 / 6, 1 / 6, 4 / 6, 0.0, 3 / 6),
    # back to front on each side, the two sides half a period apart
    "ripple": (2 / 3, 1 / 6, 1 / 3, 5 / 6, 0.0, 1 / 2),
}


def gait_phase_offsets(gait: str = "tripod") -> np.ndarray:
    """Cycle offsets (6,) of ``gait``: leg i's phase is ``(t / period + offset_i) mod 1``.

    The offset is minus the leg's lift-off time in the cycle. ``"tripod"`` equals
    :func:`hexapod_env.reference.tripod_phase_offsets`.
    """
    if gait not in GAITS:
        raise ValueError(f"gait must be one of {GAITS}, got {gait!r}")
    return np.mod(-np.array(_LIFT_OFF[gait]), 1.0)


# --- the gait -----------------------------------------------------------------------------------
def _check_finite(name: str, value: float, minimum: float | None = None, strict: bool = False):
    ok = isinstance(value, (int, float)) and math.isfinite(value)
    if ok and minimum is not None:
        ok = value > minimum if strict else value >= minimum
    if not ok:
        bound = "" if minimum is None else f" and {'>' if strict else '>='} {minimum:g}"
        raise ValueError(f"WalkParams.{name} must be finite{bound}, got {value!r}")


@dataclass(frozen=True)
class WalkParams:
    """What the gait generator makes the body do. Times in s, lengths in m, speeds in m/s.

    ``forward_speed`` and ``yaw_rate`` are the body's commanded velocity in its own frame (x
    forward, rad/s about z up); they are approached at ``acceleration`` (m/s^2) and
    ``yaw_acceleration`` (rad/s^2) from standing still. Default 0.1 m/s: a 0.12 m tripod stride
    (0.35 m for the wave), inside the leg's reach, and twice the issue's 0.05 m/s floor.
    ``period`` None takes :data:`DEFAULT_PERIOD` of the gait, ``duty_factor`` None its
    :data:`DEFAULT_DUTY_FACTOR`; the duty factor must be at least :data:`MIN_DUTY_FACTOR`.
    ``lift_height``: top of the swing above the ground. ``foot_depth``: paper-frame z of the
    feet on flat ground at the nominal posture (the paper's 1.1 m). ``stand_time``: all six
    feet down before the first step. ``shape``: ``"smooth"`` swings are quintic (C2: position,
    velocity and acceleration continuous at lift-off and touchdown) with the lift
    ``64 s^3 (1 - s)^3``; ``"paper"`` swings move at constant speed with a half-sine lift
    (velocity jumps at lift-off and touchdown, as the paper's reference). ``load_ramp``:
    fraction of the support over which a leg's load weight ramps in after touchdown and out
    before lift-off. ``lateral_speed``: commanded body velocity along y (left), m/s.
    ``foothold_offset``: each foot's neutral point (the centre of its stroke) this far from
    straight below its hip along body x, in the direction :data:`FOOTHOLD_SIGNS` (front legs
    forward, middle and rear legs backward), m; 0 puts every foot under its hip, where a
    sideways or turning stroke passes the coxa's singular line (docs/hexapod_walking.md).
    ``ramp``: :data:`COMMAND_RAMPS`. ``touchdown_lead``: fraction of the swing by which the
    lift (z) ends before the horizontal return: the foot is planned back at ground level that
    much before its touchdown, so a foot that lags its reference in z still lands on time.
    ``lift_profile``: :data:`LIFT_PROFILES`, the ``"smooth"`` swing's lift (the ``"paper"``
    shape's is a half sine either way). ``stand_still``: on a zero command, once the body has
    stopped, each leg entering the end of its support (where its load would ramp out) stays
    down, carrying its share (a swing in progress lands first), so the robot stands on six
    feet instead of stepping in place; when a command comes, each held leg lets go at its next
    such point (within a cycle) and the body speeds up once none is held.
    ``swing_blend``: fraction of a ``"paper"`` swing at each end over which the foot's
    horizontal velocity goes at a constant acceleration from the ground's (at lift-off) to the
    swing's constant speed and from it onto the ground's at the touchdown point, so the foot
    leaves and lands without a horizontal velocity jump (0: constant speed from lift-off to
    touchdown, the paper's reference; ``"smooth"`` swings are C2 anyway and ignore it). The lift
    stays the half sine.
    """

    gait: str = "tripod"
    forward_speed: float = 0.1  # m/s
    yaw_rate: float = 0.0  # rad/s
    period: float | None = None  # s
    duty_factor: float | None = None
    lift_height: float = 0.08  # m
    foot_depth: float = GROUND_Z  # m, paper z of the feet on flat ground
    acceleration: float = 0.1  # m/s^2
    yaw_acceleration: float = 0.2  # rad/s^2
    stand_time: float = 1.0  # s
    shape: str = "smooth"
    load_ramp: float = 0.15
    lateral_speed: float = field(default=0.0)  # m/s, body y (left)
    foothold_offset: float = 0.0  # m, along body x (FOOTHOLD_SIGNS)
    ramp: str = "axes"
    touchdown_lead: float = 0.0
    stand_still: bool = False
    lift_profile: str = "symmetric"
    swing_blend: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.stand_still, bool):
            raise TypeError(f"WalkParams.stand_still must be a bool, got {self.stand_still!r}")
        if self.gait not in GAITS:
            raise ValueError(f"WalkParams.gait must be one of {GAITS}, got {self.gait!r}")
        if self.shape not in GAIT_SHAPES:
            raise ValueError(f"WalkParams.shape must be one of {GAIT_SHAPES}, got {self.shape!r}")
        if self.ramp not in COMMAND_RAMPS:
            raise ValueError(f"WalkParams.ramp must be one of {COMMAND_RAMPS}, got {self.ramp!r}")
        if self.lift_profile not in LIFT_PROFILES:
            raise ValueError(
                f"WalkParams.lift_profile must be one of {LIFT_PROFILES}, got {self.lift_profile!r}"
            )
        for name in ("forward_speed", "yaw_rate", "lateral_speed", "foothold_offset"):
            _check_finite(name, getattr(self, name))
        if self.period is not None:
            _check_finite("period", self.period, 0.0, strict=True)
        for name in ("lift_height", "foot_depth", "acceleration", "yaw_acceleration"):
            _check_finite(name, getattr(self, name), 0.0, strict=True)
        _check_finite("stand_time", self.stand_time, 0.0)
        if not (
            isinstance(self.touchdown_lead, (int, float)) and 0.0 <= self.touchdown_lead <= 0.5
        ):
            raise ValueError(
                f"WalkParams.touchdown_lead must be in [0, 0.5], got {self.touchdown_lead!r}"
            )
        if not (isinstance(self.swing_blend, (int, float)) and 0.0 <= self.swing_blend <= 0.5):
            raise ValueError(
                f"WalkParams.swing_blend must be in [0, 0.5], got {self.swing_blend!r}"
            )
        if not (isinstance(self.load_ramp, (int, float)) and 0.0 <= self.load_ramp <= 0.5):
            raise ValueError(f"WalkParams.load_ramp must be in [0, 0.5], got {self.load_ramp!r}")
        duty = self.duty
        lo = MIN_DUTY_FACTOR[self.gait]
        if not (isinstance(duty, (int, float)) and math.isfinite(duty) and lo <= duty < 1.0):
            raise ValueError(
                f"WalkParams.duty_factor for a {self.gait} gait must be in [{lo:.4g}, 1), "
                f"got {duty!r}"
            )
        if self.lift_height >= self.foot_depth:
            raise ValueError("WalkParams.lift_height must be smaller than foot_depth")

    @property
    def duty(self) -> float:
        """The duty factor in use (support fraction of the period)."""
        return DEFAULT_DUTY_FACTOR[self.gait] if self.duty_factor is None else self.duty_factor

    @property
    def cycle(self) -> float:
        """The period in use, s."""
        return DEFAULT_PERIOD[self.gait] if self.period is None else self.period

    @property
    def swing_time(self) -> float:
        return (1.0 - self.duty) * self.cycle

    @property
    def support_time(self) -> float:
        return self.duty * self.cycle

    @property
    def command(self) -> tuple[float, float, float]:
        """(forward_speed, lateral_speed, yaw_rate)."""
        return (self.forward_speed, self.lateral_speed, self.yaw_rate)

    @property
    def stride(self) -> float:
        """Length of a support stroke at the commanded forward speed, m."""
        return abs(self.forward_speed) * self.support_time


def lift_bump(s, shape: str = "smooth", lift_profile: str = "symmetric"):
    """The swing's lift over the lift progress ``s`` in [0, 1] (scalar or array): (bump, its
    first and second derivatives by s), the bump 0 at both ends and 1 at the top. ``shape``
    ``"paper"``: ``sin(pi s)``; ``"smooth"``: :data:`LIFT_PROFILES` ``lift_profile``."""
    if shape != "smooth":
        return (
            np.sin(math.pi * s),
            math.pi * np.cos(math.pi * s),
            -(math.pi**2) * np.sin(math.pi * s),
        )
    if lift_profile == "symmetric":
        bump = 64.0 * s**3 * (1 - s) ** 3
        dbump = 192.0 * s**2 * (1 - s) ** 2 * (1 - 2 * s)
        ddbump = 384.0 * s * (1 - s) * (1 - 5 * s + 5 * s**2)
        return bump, dbump, ddbump
    k = 1.0 / 0.03456  # 1 / max of s^3 (1 - s)^2, at s = 0.6
    bump = k * s**3 * (1 - s) ** 2
    dbump = k * s**2 * (1 - s) * (3 - 5 * s)
    ddbump = k * s * (6 - 24 * s + 20 * s**2)
    return bump, dbump, ddbump


# --- the names that moved out of this module ------------------------------------------------------
_MOVED = {
    "hexapod_env.body_frames": (
        "N_LEGS",
        "LEG_NAMES",
        "R_BODY_TO_LEG",
        "attitude_from_quaternion",
        "body_height_from_feet",
        "body_to_leg",
        "hip_positions",
        "leg_to_body",
        "nominal_body_height",
        "planar_flow",
    ),
    "hexapod_env.gait_generator": ("FootTargets", "GaitGenerator"),
    "hexapod_env.posture": ("PostureController", "PostureParams"),
    "hexapod_env.load_sharing": ("robot_weight", "share_load"),
    "hexapod_env.body_plan": ("BodyPlan", "plan_walk"),
}
_MOVED_TO = {name: module for module, names in _MOVED.items() for name in names}


def __getattr__(name: str):
    """A moved name, from its new module (imported on first use: it imports this one)."""
    module = _MOVED_TO.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    warnings.warn(
        f"hexapod_env.gait.{name} moved to {module}.{name}; import it from there (the old path "
        "works for one release)",
        DeprecationWarning,
        stacklevel=2,
    )
    return getattr(importlib.import_module(module), name)


def __dir__() -> list[str]:
    return sorted({*globals(), *_MOVED_TO})
