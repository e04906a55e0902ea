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

from hexapod_env.body_frames import N_LEGS, hip_positions, nominal_body_height
from hexapod_env.compiled.walk_plan import plan_into
from hexapod_env.gait import WalkParams, gait_phase_offsets
from hexapod_env.load_sharing import robot_weight
from hexapod_env.robot import BodyParams, LegParams

__all__ = ["BodyPlan", "plan_walk"]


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
) -> BodyPlan:
    """The body plan of ``n_ticks`` ticks of ``walk``: :class:`GaitGenerator` stepped by ``dt``
    from its reset (row k after k steps) and :func:`share_load` of ``robot_weight(body, leg,
    payload_kg)`` over its load weights at every tick.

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
    position = np.empty((n, N_LEGS, 3))
    velocity = np.empty((n, N_LEGS, 3))
    acceleration = np.empty((n, N_LEGS, 3))
    stance = np.empty((n, N_LEGS), dtype=np.bool_)
    cycle = np.empty((n, N_LEGS))
    load = np.empty((n, N_LEGS))
    command = np.empty((n, 3))
    hips = hip_positions(body)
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
            ]
        ),
        gait_phase_offsets(walk.gait),
        hips + np.array([0.0, 0.0, -walk.foot_depth]),
        np.array([walk.forward_speed, walk.lateral_speed, walk.yaw_rate]),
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
