"""The open-loop body plan of an episode: :func:`plan_walk` and the :class:`BodyPlan` it returns.

The feet planned in the body frame at every 1 kHz tick (the compiled
:func:`hexapod_env.compiled.walk_plan.plan_into`, the same operations as
:class:`hexapod_env.gait_generator.GaitGenerator` and
:func:`hexapod_env.load_sharing.share_load`) and the planned vertical force on each foot. The
closed loops on top of it (posture, IK, the reference rows) run per tick in the simulation
(:class:`hexapod_env.simulation.BodyLayer`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hexapod_env.body_frames import (
    AXIS_FLIP,
    N_LEGS,
    ground_point_rates,
    hip_positions,
    neutral_footholds,
    nominal_body_height,
    planar_flow,
)
from hexapod_env.compiled.walk_plan import plan_into
from hexapod_env.gait import FOOTHOLD_SIGNS, WalkParams, gait_phase_offsets, lift_bump
from hexapod_env.gait_generator import _blended, _quintic, _quintic_eval
from hexapod_env.kinematics import UnreachableTargetError, inverse_kinematics
from hexapod_env.load_sharing import robot_weight
from hexapod_env.robot import BodyParams, LegParams

__all__ = [
    "COXA_LIMIT",
    "JOINT_MARGIN",
    "JOINT_RANGES",
    "SINGULAR_CLEARANCE",
    "BodyPlan",
    "command_workspace",
    "plan_walk",
    "stroke_paths",
]

JOINT_RANGES = ((-1.5708, 1.5708), (-2.0944, 2.0944), (-0.35, 2.8))
"""(lo, hi) rad of the coxa, femur and tibia joints (``assets/leg/leg.xml``, tested)."""
SINGULAR_CLEARANCE = 0.03
"""m: the least distance a foot path keeps from its coxa's singular line (paper-frame x = 0, the
points straight beside the hip), on the side of its neutral point."""
COXA_LIMIT = 1.2
"""rad: the largest coxa angle a foot path may need (the joint stops at pi/2; near it a small
sideways step swings the coxa fast)."""
JOINT_MARGIN = 0.1
"""rad: the femur and tibia stay this far inside their ranges."""


@dataclass(frozen=True, eq=False)
class BodyPlan:
    """The open-loop part of the body layer over an episode, one row per 1 kHz tick.

    Row k is the plan at time ``k dt`` (row 0: the feet at their neutral points, standing). The
    closed loops (posture from the IMU and the joints, IK into each leg's frame, the reference
    row the controller tracks) run per tick in the simulation on top of it
    (:class:`hexapod_env.simulation.BodyLayer`). Arrays are read-only; T = ``n_ticks``.

    Attributes:
        position, velocity, acceleration: (T, 6, 3) planned feet in the body frame (m, m/s,
            m/s^2), legs in :data:`LEG_NAMES` order.
        stance: (T, 6) bool, the foot is planned on the ground.
        cycle_phase: (T, 6) in [0, 1), 0 at lift-off.
        load: (T, 6) planned vertical force on each foot, N (:func:`share_load` of the
            generator's load weights; sums to ``weight`` at every tick).
        command: (T, 3) the ramped body velocity (vx m/s, vy m/s, yaw rate rad/s) in the body
            frame.
        dt: tick, s.
        nominal_height: the posture loop's target torso height above the support, m
            (:func:`nominal_body_height` of the walk's ``foot_depth``).
        weight: the weight the feet carry together, N (:func:`robot_weight`, with the payload).
        walk: the :class:`WalkParams` planned.
    """

    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    stance: np.ndarray
    cycle_phase: np.ndarray
    load: np.ndarray
    command: np.ndarray
    dt: float
    nominal_height: float
    weight: float
    walk: WalkParams

    @property
    def n_ticks(self) -> int:
        return self.position.shape[0]


def plan_walk(
    walk: WalkParams,
    n_ticks: int,
    dt: float,
    body: BodyParams = BodyParams(),
    leg: LegParams = LegParams(),
    payload_kg: float = 0.0,
    com_xy=(0.0, 0.0),
    commands=None,
) -> BodyPlan:
    """The body plan of ``n_ticks`` ticks of ``walk``: :class:`GaitGenerator` stepped by ``dt``
    from its reset (row k after k steps) and :func:`share_load` of ``robot_weight(body, leg,
    payload_kg)`` over its load weights at every tick, balanced about ``com_xy`` (the centre of
    mass in the body frame, m: :func:`hexapod_env.load_sharing.model_com_xy`).

    ``commands``: None walks ``walk``'s fixed command; a (n_ticks, 3) array is a command
    schedule, row k the (vx, vy, yaw rate) in force during the step to row k (the generator's
    ``set_command`` before its step k): the speed ramps to each new command from where it is
    and the swings replan to it, so a change moves no foot reference by a jump.

    Compiled (numba): the same operations as :class:`GaitGenerator` and :func:`share_load`
    (tested against them), about 1000x faster than stepping the generator in Python, so an env
    can plan every episode at reset (a 21 s episode: see ``eval/studies/bench.py``).

    Raises ValueError for ``n_ticks`` < 1, ``dt`` not finite and > 0, or a bad ``payload_kg``.
    """
    if not (isinstance(n_ticks, (int, np.integer)) and n_ticks >= 1):
        raise ValueError(f"n_ticks must be an int >= 1, got {n_ticks!r}")
    if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be finite and > 0, got {dt!r}")
    weight = robot_weight(body, leg, payload_kg)
    n = int(n_ticks)
    com = np.asarray(com_xy, dtype=float)
    if com.shape != (2,) or not np.all(np.isfinite(com)):
        raise ValueError(f"com_xy must be 2 finite numbers (m), got {com_xy!r}")
    if commands is None:
        schedule = np.empty((n, 3))
        schedule[:] = walk.command
    else:
        schedule = np.ascontiguousarray(commands, dtype=float)
        if schedule.shape != (n, 3) or not np.all(np.isfinite(schedule)):
            raise ValueError(
                f"commands must be a finite (n_ticks, 3) = ({n}, 3) array, got shape "
                f"{schedule.shape}"
            )
    position = np.empty((n, N_LEGS, 3))
    velocity = np.empty((n, N_LEGS, 3))
    acceleration = np.empty((n, N_LEGS, 3))
    stance = np.empty((n, N_LEGS), dtype=np.bool_)
    cycle = np.empty((n, N_LEGS))
    load = np.empty((n, N_LEGS))
    command = np.empty((n, 3))
    plan_into(
        np.array(
            [
                walk.stand_time,
                walk.cycle,
                walk.duty,
                walk.acceleration,
                walk.yaw_acceleration,
                walk.lift_height,
                1.0 if walk.shape == "smooth" else 0.0,
                walk.load_ramp,
                weight,
                float(dt),
                com[0],
                com[1],
                1.0 if walk.ramp == "line" else 0.0,
                walk.touchdown_lead,
                1.0 if walk.stand_still else 0.0,
                1.0 if walk.lift_profile == "steep_landing" else 0.0,
                0.0 if walk.shape == "smooth" else walk.swing_blend,
            ]
        ),
        gait_phase_offsets(walk.gait),
        neutral_footholds(walk.foot_depth, walk.foothold_offset, body, FOOTHOLD_SIGNS),
        schedule,
        position,
        velocity,
        acceleration,
        stance,
        cycle,
        load,
        command,
    )
    arrays = (position, velocity, acceleration, stance, cycle, load, command)
    for a in arrays:
        a.flags.writeable = False
    return BodyPlan(
        *arrays,
        dt=float(dt),
        nominal_height=nominal_body_height(walk.foot_depth, body, leg),
        weight=weight,
        walk=walk,
    )


# --- the workspace of the commands ----------------------------------------------------------------
def stroke_paths(
    walk: WalkParams, command, body: BodyParams = BodyParams(), samples: int = 41
) -> tuple[np.ndarray, np.ndarray]:
    """Where each foot goes over a cycle of the steady command (vx, vy, yaw rate): the support
    arc from touchdown to lift-off and the swing back (the plan's own curves: a ground point's
    flow, then the quintic or constant-speed return, with its blends), ``samples``
    points each.

    Returns (support, swing), each (samples, 6, 3) in the body frame, m; the swing's z is the
    lift ``lift_height x bump(s)`` above the support's.
    """
    neutral = neutral_footholds(walk.foot_depth, walk.foothold_offset, body, FOOTHOLD_SIGNS)
    v = np.asarray(command[:2], dtype=float)
    w = float(command[2])
    half = walk.support_time / 2.0
    s = np.linspace(-half, half, samples)[:, None]
    support = planar_flow(np.broadcast_to(neutral, (samples, N_LEGS, 3)), v, w, s)
    lift_off = planar_flow(neutral, v, w, half)
    touchdown = planar_flow(neutral, v, w, -half)
    u = np.linspace(0.0, 1.0, samples)
    uz = np.minimum(u / (1.0 - walk.touchdown_lead), 1.0)  # the lift ends first
    if walk.shape == "smooth":
        v0, a0 = ground_point_rates(lift_off, v, w)
        v1, a1 = ground_point_rates(touchdown, v, w)
        coef = _quintic(lift_off, v0, a0, touchdown, v1, a1, walk.swing_time)
        swing = _quintic_eval(coef, u[:, None, None], walk.swing_time)[0]
    elif walk.swing_blend > 0.0:  # from and onto the ground's velocity, constant in between
        T = walk.swing_time
        v0 = ground_point_rates(lift_off, v, w)[0]
        v1 = ground_point_rates(touchdown, v, w)[0]
        t = u[:, None, None] * T
        swing = _blended(lift_off, v0, touchdown, v1, T, 0.0, walk.swing_blend * T, t)[0]
    else:
        swing = lift_off + u[:, None, None] * (touchdown - lift_off)
    bump = lift_bump(uz, walk.shape, walk.lift_profile)[0]
    swing[..., 2] = neutral[:, 2] + walk.lift_height * bump[:, None]
    return support, swing


def command_workspace(
    walk: WalkParams,
    command,
    body: BodyParams = BodyParams(),
    leg: LegParams = LegParams(),
    max_shift: float = 0.1,
) -> str | None:
    """Why the legs cannot walk the steady ``command`` (vx m/s, vy m/s, yaw rate rad/s) with
    ``walk``'s gait and footholds, or None if they can.

    Every point of every foot's cycle (:func:`stroke_paths`), shifted along the leg's z by up
    to ``max_shift`` (the posture loop's), must (1) keep :data:`SINGULAR_CLEARANCE` from its
    coxa's singular line on its neutral point's side (paper-frame x = 0 straight beside the hip,
    where the coxa would need pi/2 and a step across it flips the leg; a foot under its hip,
    ``foothold_offset`` 0, may only stroke in the leg's own x-z plane), (2) need a coxa angle of
    at most :data:`COXA_LIMIT`, (3) be within the leg's reach with the femur and tibia
    :data:`JOINT_MARGIN` inside :data:`JOINT_RANGES`.
    """
    hips = hip_positions(body)
    support, swing = stroke_paths(walk, command, body)
    path = np.concatenate([support, swing]) - hips
    path = path * AXIS_FLIP  # paper frames (samples, 6, 3)
    side = np.sign(walk.foothold_offset) * np.asarray(FOOTHOLD_SIGNS)
    for i in range(N_LEGS):
        x, y = path[:, i, 0], path[:, i, 1]
        if side[i] == 0.0:
            if np.any(np.abs(y) > 1e-9):
                return (
                    f"leg {i} strokes sideways under its hip (foothold_offset 0): its path "
                    "crosses the coxa's singular line straight beside the hip (paper x = 0)"
                )
        elif np.min(side[i] * x) < SINGULAR_CLEARANCE:
            return (
                f"leg {i}'s stroke comes within {SINGULAR_CLEARANCE:g} m of its coxa's singular "
                f"line (closest {np.min(side[i] * x):.3f} m, the stroke is too long for the "
                f"foothold offset {walk.foothold_offset:g} m)"
            )
    shifted = np.concatenate([path + np.array([0.0, 0.0, dz]) for dz in (-max_shift, max_shift)])
    try:
        q = inverse_kinematics(shifted, leg)
    except UnreachableTargetError as exc:
        return f"a foot leaves the leg's reach ({exc})"
    coxa = float(np.max(np.abs(q[..., 0])))
    if coxa > COXA_LIMIT:
        return f"the stroke needs a coxa angle of {coxa:.2f} rad (at most {COXA_LIMIT:g})"
    for j, name in ((1, "femur"), (2, "tibia")):
        lo, hi = JOINT_RANGES[j]
        if np.min(q[..., j]) < lo + JOINT_MARGIN or np.max(q[..., j]) > hi - JOINT_MARGIN:
            return (
                f"the {name} leaves its range [{lo:g}, {hi:g}] rad less {JOINT_MARGIN:g} rad "
                f"(needs {np.min(q[..., j]):.2f} to {np.max(q[..., j]):.2f})"
            )
    return None
