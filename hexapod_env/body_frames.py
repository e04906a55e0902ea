"""The hexapod's frames: body and leg frames, hips, attitude, height, ground-point motion.

Pure numpy (no MuJoCo), batched over the six legs (arrays of shape (6, ...)).

Frames and units (SI, angles in rad):

* **body frame**: the torso body of ``assets/hexapod/hexapod.xml`` (origin at the middle
  module's centre, x forward, y left, **z up**, MuJoCo's convention).
* **leg (paper) frame** of leg i: origin at its joint 1 (the hip), x forward, y right, **z down**
  (``docs/conventions.md``). Its pose in the body frame is a translation to the hip
  :func:`hip_positions` and the rotation ``R = diag(1, -1, -1)`` (the leg's attachment frame is
  turned by pi about x): ``p_leg = R (p_body - hip_i)``; :func:`body_to_leg`.
* legs in :data:`LEG_NAMES` order, the actuator order of
  ``hexapod_env.assets.HEXAPOD_LEG_PREFIXES`` (front_left, front_right, middle_left, ...).

A support foot is a point fixed on the ground: in the body frame it moves backward at the body's
speed and turns about the body at minus the yaw rate (:func:`planar_flow`,
:func:`ground_point_rates`).
"""

from __future__ import annotations

import math

import numpy as np

from hexapod_env.robot import GROUND_Z, BodyParams, LegParams

__all__ = [
    "AXIS_FLIP",
    "LEG_NAMES",
    "N_LEGS",
    "R_BODY_TO_LEG",
    "attitude_from_quaternion",
    "body_height_from_feet",
    "body_to_leg",
    "ground_point_rates",
    "hip_positions",
    "leg_to_body",
    "neutral_footholds",
    "nominal_body_height",
    "planar_flow",
]

N_LEGS = 6
LEG_NAMES = ("front_left", "front_right", "middle_left", "middle_right", "rear_left", "rear_right")
"""Leg order of every (6, ...) array: ``hexapod_env.assets.HEXAPOD_LEG_PREFIXES`` without the
trailing underscore (tested)."""

R_BODY_TO_LEG = np.diag([1.0, -1.0, -1.0])
"""Rotation from the body frame to every leg's paper frame (and back: it is its own inverse)."""
AXIS_FLIP = np.array([1.0, -1.0, -1.0])
"""The diagonal of :data:`R_BODY_TO_LEG`: a vector (velocity, acceleration) times it is the
same vector in a leg's frame, and back."""


def hip_positions(body: BodyParams = BodyParams()) -> np.ndarray:
    """Joint-1 (hip) positions in the body frame, (6, 3), m, legs in :data:`LEG_NAMES` order.

    Hip of module m, side s: ``(module_x[m], +-hip_lateral, -module_thickness / 2)`` (left +y):
    the attachment frames of ``hexapod.xml`` / ``hexapod_env.assets.hexapod_spec``.
    """
    hips = np.empty((N_LEGS, 3))
    for m, x in enumerate(body.module_x()):
        for s, sign in enumerate((1.0, -1.0)):
            hips[2 * m + s] = (x, sign * body.hip_lateral, -body.module_thickness / 2.0)
    return hips


def neutral_footholds(
    foot_depth: float = GROUND_Z,
    foothold_offset: float = 0.0,
    body: BodyParams = BodyParams(),
    signs=(1.0, 1.0, -1.0, -1.0, -1.0, -1.0),
) -> np.ndarray:
    """Each foot's neutral point (the centre of its stroke) in the body frame, (6, 3), m:
    ``foot_depth`` below its hip, moved ``foothold_offset`` along body x in the direction
    ``signs`` (:data:`hexapod_env.gait.FOOTHOLD_SIGNS`: front feet forward, middle and rear
    feet backward)."""
    neutral = hip_positions(body) + np.array([0.0, 0.0, -foot_depth])
    if foothold_offset != 0.0:
        neutral[:, 0] += foothold_offset * np.asarray(signs, dtype=float)
    return neutral


def body_to_leg(p_body, hips: np.ndarray) -> np.ndarray:
    """Points (..., 6, 3) in the body frame -> each leg's paper frame: ``R (p - hip_i)``, m."""
    return (np.asarray(p_body, dtype=float) - hips) * AXIS_FLIP


def leg_to_body(p_leg, hips: np.ndarray) -> np.ndarray:
    """Points (..., 6, 3) in each leg's paper frame -> the body frame: ``R p + hip_i``, m."""
    return np.asarray(p_leg, dtype=float) * AXIS_FLIP + hips


def nominal_body_height(
    foot_depth: float = GROUND_Z, body: BodyParams = BodyParams(), leg: LegParams = LegParams()
) -> float:
    """Height of the torso origin above flat ground when every foot point is ``foot_depth``
    below its hip (paper z), m: ``foot_depth + module_thickness / 2 + foot_radius`` (1.15 m at
    the defaults, the ``home`` keyframe)."""
    return foot_depth + body.module_thickness / 2.0 + leg.foot_radius


def attitude_from_quaternion(quat) -> tuple[float, float, float]:
    """(roll, pitch, yaw) in rad of a body-to-world quaternion (w, x, y, z) (MuJoCo's
    ``framequat`` / free-joint order), Z-Y-X convention: ``R = Rz(yaw) Ry(pitch) Rx(roll)``.
    Roll > 0 lifts the left side, pitch > 0 lowers the nose."""
    w, x, y, z = (float(v) for v in quat)
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2.0 * (w * y - z * x))))
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return roll, pitch, yaw


def _tilt_matrix(roll: float, pitch: float) -> np.ndarray:
    cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    return ry @ rx


def body_height_from_feet(
    foot_leg,
    stance,
    roll: float,
    pitch: float,
    hips: np.ndarray,
    foot_radius: float = LegParams().foot_radius,
) -> float:
    """Proprioceptive body height, m: mean over the stance feet of the torso origin's height
    above the foot's sole, with the feet from the joint angles (FK, paper frames, (6, 3)) and the
    attitude from the IMU. Works on uneven ground (it is the height above the support, not above
    a nominal floor). NaN when no leg is in stance."""
    stance = np.asarray(stance, dtype=bool)
    if not np.any(stance):
        return math.nan
    feet = leg_to_body(foot_leg, hips)[stance]
    up = _tilt_matrix(roll, pitch)[2]  # world z of body-frame vectors (yaw does not matter)
    return float(-np.mean(feet @ up)) + foot_radius


# --- the planar motion of a ground point seen from a moving body --------------------------------
def planar_flow(p, speed, yaw_rate, s) -> np.ndarray:
    """Where a ground-fixed point at body-frame ``p`` (..., 3) is after the body has moved for
    ``s`` s (may be negative) at body-frame velocity ``speed`` (vx, vy) and ``yaw_rate``
    (``speed`` (..., 2), ``yaw_rate`` and ``s`` broadcast against ``p[..., 0]``).

    The body's planar twist is constant, so the point obeys ``p' = -v - w x p``; exactly:
    ``p(s)_xy = Rz(-w s) (p_xy - A(s) v)`` with ``A = [[S, -C], [C, S]]``, ``S = sin(w s) / w``,
    ``C = (1 - cos(w s)) / w`` (sinc forms, exact at w = 0). z is unchanged.
    """
    p = np.asarray(p, dtype=float)
    s = np.asarray(s, dtype=float)
    speed = np.asarray(speed, dtype=float)
    th = np.asarray(yaw_rate, dtype=float) * s
    big_s = s * np.sinc(th / math.pi)
    big_c = s * np.sin(th / 2.0) * np.sinc(th / (2.0 * math.pi))
    vx, vy = speed[..., 0], speed[..., 1]
    dx = big_s * vx - big_c * vy
    dy = big_c * vx + big_s * vy
    qx, qy = p[..., 0] - dx, p[..., 1] - dy
    c, sn = np.cos(th), np.sin(th)
    out = np.array(p, copy=True)
    out[..., 0] = c * qx + sn * qy
    out[..., 1] = -sn * qx + c * qy
    return out


def ground_point_rates(p, speed, yaw_rate: float):
    """Velocity and acceleration (..., 3) of ground-fixed points at ``p`` in the body frame."""
    speed = np.asarray(speed, dtype=float)
    v = np.zeros_like(p)
    v[..., 0] = -speed[..., 0] + yaw_rate * p[..., 1]
    v[..., 1] = -speed[..., 1] - yaw_rate * p[..., 0]
    a = np.zeros_like(p)
    a[..., 0] = yaw_rate * v[..., 1]
    a[..., 1] = -yaw_rate * v[..., 0]
    return v, a
