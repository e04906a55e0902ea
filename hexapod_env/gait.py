"""The hexapod's body layer: gait pattern, body-frame foot planning, posture and load sharing.

Pure numpy (no MuJoCo), batched over the six legs (arrays of shape (6, ...)), so the same code
can feed a Python prototype, a precomputed reference table or, ported, the compiled 1 kHz loop.

Why a body layer: tracking six per-leg foot references, each in its own leg frame, does not make
a free-floating body walk (issue 9): with the single-leg reference copied six times the feet of
the two tripods push the ground at different speeds (one tripod strokes while the other stands
still on its touchdown dwell), nothing keeps the torso level, and no leg knows the share of the
weight it carries. Here the feet are planned in the *body* frame, where "walking at speed v" has
one meaning for every leg: a support foot is a point fixed on the ground, so in the body frame it
moves backward at the body's speed (and turns about the body at minus the yaw rate); a swing
foot returns ahead with a lift.

Frames and units (SI, angles in rad):

* **body frame**: the torso body of ``assets/hexapod/hexapod.xml`` (origin at the middle
  module's centre, x forward, y left, **z up**, MuJoCo's convention).
* **leg (paper) frame** of leg i: origin at its joint 1 (the hip), x forward, y right, **z down**
  (``docs/conventions.md``). Its pose in the body frame is a translation to the hip
  :func:`hip_positions` and the rotation ``R = diag(1, -1, -1)`` (the leg's attachment frame is
  turned by pi about x): ``p_leg = R (p_body - hip_i)``; :func:`body_to_leg`.
* legs in :data:`LEG_NAMES` order, the actuator order of
  ``hexapod_env.assets.HEXAPOD_LEG_PREFIXES`` (front_left, front_right, middle_left, ...).
* **cycle phase** of a leg in [0, 1): 0 at lift-off; swing on [0, 1 - duty), support on
  [1 - duty, 1). Leg i's phase is ``(t / period + offset_i) mod 1`` (:func:`gait_phase_offsets`).

Pieces:

* :class:`WalkParams` and :class:`GaitGenerator`: the gait pattern (tripod, wave, ripple), the
  commanded forward speed and yaw rate (ramped with acceleration limits), the foot references
  (position, velocity, acceleration) in the body frame and in each leg's frame, the stance flags
  and a per-leg load weight that ramps in after touchdown and out before lift-off.
* :class:`PostureParams` and :class:`PostureController`: a PI on body height and roll/pitch (from
  the IMU) that shifts the feet along each leg's z, so the torso stays level at its nominal height.
* :func:`share_load`: the weight (body, legs and payload) split among the legs in support so
  that forces and moments about the centre of mass balance; the per-leg force the dynamic law's
  feed-forward ``J^T (0, 0, F)`` can use.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numba
import numpy as np

from hexapod_env.robot import GRAVITY, GROUND_Z, BodyParams, LegParams

__all__ = [
    "DEFAULT_DUTY_FACTOR",
    "DEFAULT_PERIOD",
    "GAITS",
    "GAIT_SHAPES",
    "LEG_NAMES",
    "MIN_DUTY_FACTOR",
    "R_BODY_TO_LEG",
    "BodyPlan",
    "FootTargets",
    "GaitGenerator",
    "PostureController",
    "PostureParams",
    "WalkParams",
    "attitude_from_quaternion",
    "body_height_from_feet",
    "body_to_leg",
    "gait_phase_offsets",
    "hip_positions",
    "leg_to_body",
    "nominal_body_height",
    "plan_walk",
    "planar_flow",
    "robot_weight",
    "share_load",
]

N_LEGS = 6
LEG_NAMES = ("front_left", "front_right", "middle_left", "middle_right", "rear_left", "rear_right")
"""Leg order of every (6, ...) array: ``hexapod_env.assets.HEXAPOD_LEG_PREFIXES`` without the
trailing underscore (tested)."""

GAITS = ("tripod", "wave", "ripple")
GAIT_SHAPES = ("paper", "smooth")
MIN_DUTY_FACTOR = {"tripod": 0.5, "ripple": 2.0 / 3.0, "wave": 5.0 / 6.0}
"""Smallest duty factor at which the gait never has two legs of one support group in the air at
once (tripod: three feet down; ripple: four; wave: five)."""
DEFAULT_DUTY_FACTOR = {"tripod": 0.6, "ripple": 0.75, "wave": 0.875}
"""Default duty factors: the minimum plus some overlap, so the load passes from one support
group to the next while both are on the ground."""
DEFAULT_PERIOD = {"tripod": 2.0, "ripple": 3.0, "wave": 4.0}
"""Default step periods, s: swings of 0.8 s (tripod), 0.75 s (ripple) and 0.5 s (wave), so the
feet of the slower gaits do not have to return a longer stride in a shorter swing."""

R_BODY_TO_LEG = np.diag([1.0, -1.0, -1.0])
"""Rotation from the body frame to every leg's paper frame (and back: it is its own inverse)."""
_FLIP = np.array([1.0, -1.0, -1.0])
_FREEZE = 0.2  # last fraction of a swing over which the touchdown point is no longer replanned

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


# --- frames -------------------------------------------------------------------------------------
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


def body_to_leg(p_body, hips: np.ndarray) -> np.ndarray:
    """Points (..., 6, 3) in the body frame -> each leg's paper frame: ``R (p - hip_i)``, m."""
    return (np.asarray(p_body, dtype=float) - hips) * _FLIP


def leg_to_body(p_leg, hips: np.ndarray) -> np.ndarray:
    """Points (..., 6, 3) in each leg's paper frame -> the body frame: ``R p + hip_i``, m."""
    return np.asarray(p_leg, dtype=float) * _FLIP + hips


def nominal_body_height(
    foot_depth: float = GROUND_Z, body: BodyParams = BodyParams(), leg: LegParams = LegParams()
) -> float:
    """Height of the torso origin above flat ground when every foot point is ``foot_depth``
    below its hip (paper z), m: ``foot_depth + module_thickness / 2 + foot_radius`` (1.15 m at
    the defaults, the ``home`` keyframe)."""
    return foot_depth + body.module_thickness / 2.0 + leg.foot_radius


def robot_weight(
    body: BodyParams = BodyParams(),
    leg: LegParams = LegParams(),
    payload_kg: float = 0.0,
    gravity: float = GRAVITY,
) -> float:
    """Weight the feet carry together, N: body modules, six legs and the payload.

    The legs count too: a leg's own segments are in its dynamic model G(q) as if it hung from
    the hip, so the ground force under a support foot is its share of the whole robot's weight.
    """
    if not (math.isfinite(payload_kg) and payload_kg >= 0.0):
        raise ValueError(f"payload_kg must be finite and >= 0, got {payload_kg!r}")
    return gravity * (body.total_mass + N_LEGS * leg.total_mass + payload_kg)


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


def _ground_point_rates(p, speed, yaw_rate: float):
    """Velocity and acceleration (..., 3) of ground-fixed points at ``p`` in the body frame."""
    speed = np.asarray(speed, dtype=float)
    v = np.zeros_like(p)
    v[..., 0] = -speed[..., 0] + yaw_rate * p[..., 1]
    v[..., 1] = -speed[..., 1] - yaw_rate * p[..., 0]
    a = np.zeros_like(p)
    a[..., 0] = yaw_rate * v[..., 1]
    a[..., 1] = -yaw_rate * v[..., 0]
    return v, a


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

    def __post_init__(self) -> None:
        if self.gait not in GAITS:
            raise ValueError(f"WalkParams.gait must be one of {GAITS}, got {self.gait!r}")
        if self.shape not in GAIT_SHAPES:
            raise ValueError(f"WalkParams.shape must be one of {GAIT_SHAPES}, got {self.shape!r}")
        for name in ("forward_speed", "yaw_rate", "lateral_speed"):
            _check_finite(name, getattr(self, name))
        if self.period is not None:
            _check_finite("period", self.period, 0.0, strict=True)
        for name in ("lift_height", "foot_depth", "acceleration", "yaw_acceleration"):
            _check_finite(name, getattr(self, name), 0.0, strict=True)
        _check_finite("stand_time", self.stand_time, 0.0)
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
    def stride(self) -> float:
        """Length of a support stroke at the commanded forward speed, m."""
        return abs(self.forward_speed) * self.support_time


@dataclass(frozen=True)
class FootTargets:
    """Foot references of the six legs at one tick.

    ``position``, ``velocity``, ``acceleration``: (6, 3) in each leg's paper frame (m, m/s,
    m/s^2), what the leg controllers track (add a posture shift to ``position[:, 2]``).
    ``position_body``: (6, 3) the same points in the body frame. ``stance``: (6,) bool, the foot
    is planned on the ground. ``cycle_phase``: (6,) in [0, 1), 0 at lift-off. ``load_weight``:
    (6,) in [0, 1], the share weight of :func:`share_load` (0 in swing, ramps at the ends of the
    support). ``speed``: (vx, vy, yaw rate) the body is commanded at this tick.
    """

    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    position_body: np.ndarray
    stance: np.ndarray
    cycle_phase: np.ndarray
    load_weight: np.ndarray
    speed: np.ndarray


def _quintic(p0, v0, a0, p1, v1, a1, duration):
    """Coefficients (6, ...) of p(s), s in [0, 1], matching p, v, a (per second) at both ends."""
    T = duration
    v0, v1, a0, a1 = v0 * T, v1 * T, a0 * T * T, a1 * T * T
    c0, c1, c2 = p0, v0, a0 / 2.0
    d = p1 - (c0 + c1 + c2)
    dv = v1 - (c1 + 2.0 * c2)
    da = a1 - 2.0 * c2
    return np.stack(
        [
            c0,
            c1,
            c2,
            10.0 * d - 4.0 * dv + 0.5 * da,
            -15.0 * d + 7.0 * dv - da,
            6.0 * d - 3.0 * dv + 0.5 * da,
        ]
    )


def _quintic_eval(coef, s, duration):
    c0, c1, c2, c3, c4, c5 = coef
    pos = c0 + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5))))
    vel = c1 + s * (2 * c2 + s * (3 * c3 + s * (4 * c4 + s * 5 * c5)))
    acc = 2 * c2 + s * (6 * c3 + s * (12 * c4 + s * 20 * c5))
    return pos, vel / duration, acc / duration**2


class GaitGenerator:
    """Foot references of the six legs planned in the body frame, stepped tick by tick.

    Stateful (like the compiled loop it is meant for): :meth:`reset` puts every foot at its
    neutral point (below its hip at ``foot_depth``) and the clock at 0; each :meth:`step`
    advances by ``dt``. Per leg:

    * **support**: the foot is a ground point: :func:`planar_flow` moves it by the body's motion
      over the tick (backward at the body speed, turning at minus the yaw rate);
    * **swing** (from lift-off, phase 0, to touchdown, phase ``1 - duty``): from the foot's
      position, velocity and acceleration at lift-off to the touchdown point, the point that a
      half support later flows onto the neutral point (so strokes are centred under the hip),
      arriving with the ground's velocity there (no slip at touchdown), with a lift of
      ``lift_height``. ``"smooth"``: a quintic in x, y; ``"paper"``: constant speed. Re-planned
      every tick from the current state (see :meth:`_swing_to`), so a changed command still
      lands right.

    A leg whose phase is in its swing window when walking starts skips that swing (stays down
    until its next lift-off), so the robot never starts with a foot in mid-air.

    Args:
        params: the walk (gait, speed, timing).
        body: body geometry (the hips' positions).
        leg: leg geometry (the foot radius of the nominal height).
    """

    def __init__(
        self,
        params: WalkParams = WalkParams(),
        body: BodyParams = BodyParams(),
        leg: LegParams = LegParams(),
    ):
        self.params = params
        self.body = body
        self.leg = leg
        self.hips = hip_positions(body)
        self.offsets = gait_phase_offsets(params.gait)
        self.neutral = self.hips + np.array([0.0, 0.0, -params.foot_depth])
        self.reset()

    def reset(self, forward_speed: float | None = None, yaw_rate: float | None = None) -> None:
        """Feet at their neutral points, standing still, clock at 0; optionally new commands."""
        p = self.params
        self.command = np.array(
            [
                p.forward_speed if forward_speed is None else float(forward_speed),
                p.lateral_speed,
                p.yaw_rate if yaw_rate is None else float(yaw_rate),
            ]
        )
        if not np.all(np.isfinite(self.command)):
            raise ValueError("forward_speed and yaw_rate must be finite")
        self.speed = np.zeros(3)  # (vx, vy, w) the body is planned at now
        self.time = 0.0
        self.foot = self.neutral.copy()
        self.foot_vel = np.zeros((N_LEGS, 3))
        self.foot_acc = np.zeros((N_LEGS, 3))
        self.swinging = np.zeros(N_LEGS, dtype=bool)
        self.has_swung = np.zeros(N_LEGS, dtype=bool)
        self.phase = self.offsets.copy()  # cycle phase, meaningful once walking
        self._s = np.zeros(N_LEGS)  # swing progress of the stored state, [0, 1]
        self._target = np.zeros((3, N_LEGS, 3))  # touchdown position, velocity, acceleration
        self._z_level = self.foot[:, 2].copy()  # body z of the ground under each swing
        self._walking = False

    def set_command(self, forward_speed: float | None = None, yaw_rate: float | None = None):
        """New commanded velocity, approached at the acceleration limits from now on."""
        if forward_speed is not None:
            if not math.isfinite(forward_speed):
                raise ValueError(f"forward_speed must be finite, got {forward_speed!r}")
            self.command[0] = forward_speed
        if yaw_rate is not None:
            if not math.isfinite(yaw_rate):
                raise ValueError(f"yaw_rate must be finite, got {yaw_rate!r}")
            self.command[2] = yaw_rate

    def _touchdown(self, speed):
        """Touchdown points, velocities and accelerations (6, 3) for the body twist ``speed``
        ((vx, vy, w), or (6, 3): one per leg)."""
        p = self.params
        speed = np.asarray(speed, dtype=float)
        v_b, w_b = speed[..., :2], speed[..., 2]
        target = planar_flow(self.neutral, v_b, w_b, -p.support_time / 2.0)
        v, a = _ground_point_rates(target, v_b, w_b)
        return target, v, a

    def step(self, dt: float) -> FootTargets:
        """Advance the plan by ``dt`` s and return the references at the new time."""
        if not (math.isfinite(dt) and dt > 0):
            raise ValueError(f"dt must be finite and > 0, got {dt!r}")
        p = self.params
        self.time += dt
        walking = self.time > p.stand_time + 1e-12
        if walking:
            limits = np.array([p.acceleration, p.acceleration, p.yaw_acceleration]) * dt
            self.speed += np.clip(self.command - self.speed, -limits, limits)
        v_b, w_b = self.speed[:2], self.speed[2]
        before = self.foot.copy()
        # support: every foot on the ground moves with the ground
        down = ~self.swinging
        self._flow(down, dt)
        if not walking:
            return self._targets()
        start = not self._walking
        self._walking = True
        new_phase = np.mod((self.time - p.stand_time) / p.cycle + self.offsets, 1.0)
        swing_end = 1.0 - p.duty
        # lift-off: the phase wrapped past 0 during this tick (or starts at 0 with the first step)
        wrapped = (self.offsets == 0.0) if start else (new_phase < self.phase - 0.5)
        lift = wrapped & ~self.swinging
        if np.any(lift):
            # the foot's state at the lift-off instant, a fraction of this tick ago
            since = np.minimum(new_phase * p.cycle, dt)
            at_lift = planar_flow(before, v_b, w_b, dt - since)
            vel, acc = _ground_point_rates(at_lift, v_b, w_b)
            self.foot[lift], self.foot_vel[lift], self.foot_acc[lift] = (
                at_lift[lift],
                vel[lift],
                acc[lift],
            )
            self._z_level[lift] = at_lift[lift, 2]
            self._s[lift] = 0.0
            self.swinging |= lift
            self.has_swung |= lift
        self.phase = new_phase
        if np.any(self.swinging):
            s_new = np.where(self.swinging, np.minimum(new_phase / swing_end, 1.0), 0.0)
            land = self.swinging & (new_phase >= swing_end)
            self._swing_to(self.swinging, s_new)
            if np.any(land):
                # the rest of the tick after touchdown is support
                self._flow(land, (new_phase - swing_end) * p.cycle)
                self.swinging &= ~land
        return self._targets()

    def _flow(self, legs: np.ndarray, s) -> None:
        """Move the feet of ``legs`` as ground points for ``s`` s (scalar or (6,))."""
        moved = planar_flow(self.foot, self.speed[:2], self.speed[2], s)
        vel, acc = _ground_point_rates(moved, self.speed[:2], self.speed[2])
        self.foot[legs], self.foot_vel[legs], self.foot_acc[legs] = (
            moved[legs],
            vel[legs],
            acc[legs],
        )

    def _swing_to(self, legs: np.ndarray, s_new: np.ndarray) -> None:
        """Advance the swing of ``legs`` from their stored progress :attr:`_s` to ``s_new``.

        The horizontal plan is redone every tick from the foot's current state to the touchdown
        point of the current command over the remaining swing time (a receding plan): with a
        steady command it is the lift-off plan itself (a quintic's remainder is the quintic
        through the same end conditions); when the command changes, the foot still lands on the
        right point with the ground's velocity, and stays C2 (``"smooth"``).
        """
        p = self.params
        T = p.swing_time
        s0 = self._s
        # the body speed at touchdown, as the acceleration limits will bring it there (exact for
        # a steady command, so the target does not move while the speed ramps); frozen over the
        # last FREEZE of the swing, where chasing a moved target would need large accelerations
        t_left = ((1.0 - s0) * T)[:, None]
        limits = np.array([p.acceleration, p.acceleration, p.yaw_acceleration])
        at_touchdown = self.speed + np.clip(
            self.command - self.speed, -limits * t_left, limits * t_left
        )
        replan = legs & (s0 <= 1.0 - _FREEZE)
        if np.any(replan):
            self._target[:, replan] = np.stack(self._touchdown(at_touchdown))[:, replan]
        target, v1, a1 = self._target
        s0 = self._s
        remaining = np.maximum((1.0 - s0) * T, 1e-9)[:, None]
        local = np.clip((s_new - s0) / np.maximum(1.0 - s0, 1e-12), 0.0, 1.0)[:, None]
        if p.shape == "smooth":
            coef = _quintic(self.foot, self.foot_vel, self.foot_acc, target, v1, a1, remaining)
            pos, vel, acc = _quintic_eval(coef, local, remaining)
        else:  # constant speed to the touchdown point
            vel = (target - self.foot) / remaining
            pos = self.foot + vel * local * remaining
            acc = np.zeros_like(pos)
        sz = s_new
        if p.shape == "smooth":
            bump = 64.0 * sz**3 * (1 - sz) ** 3
            dbump = 192.0 * sz**2 * (1 - sz) ** 2 * (1 - 2 * sz)
            ddbump = 384.0 * sz * (1 - sz) * (1 - 5 * sz + 5 * sz**2)
        else:
            bump = np.sin(math.pi * sz)
            dbump = math.pi * np.cos(math.pi * sz)
            ddbump = -(math.pi**2) * np.sin(math.pi * sz)
        H = p.lift_height
        pos[:, 2] = self._z_level + H * bump
        vel[:, 2] = H * dbump / T
        acc[:, 2] = H * ddbump / T**2
        landed = s_new >= 1.0
        # touchdown exactly on the plan's end
        pos[landed], vel[landed], acc[landed] = target[landed], v1[landed], a1[landed]
        pos[landed, 2] = self._z_level[landed]
        vel[landed, 2] = 0.0
        acc[landed, 2] = 0.0
        self.foot[legs], self.foot_vel[legs], self.foot_acc[legs] = pos[legs], vel[legs], acc[legs]
        self._s = np.where(legs, s_new, self._s)

    def load_weight(self) -> np.ndarray:
        """(6,) in [0, 1]: 0 in swing, 1 in mid-support, linear ramps over ``load_ramp`` of the
        support after touchdown and before lift-off. Before its first swing a leg has carried
        load since the start, so it only ramps out (the first lifters during the end of
        ``stand_time``)."""
        p = self.params
        ramp_time = p.load_ramp * p.support_time
        if not self._walking:
            if ramp_time == 0.0:
                return np.ones(N_LEGS)
            out = np.clip((p.stand_time - self.time) / ramp_time, 0.0, 1.0)
            return np.where(self.offsets == 0.0, out, 1.0)
        if p.load_ramp == 0.0:
            return np.where(self.swinging, 0.0, 1.0)
        sigma = (self.phase - (1.0 - p.duty)) / p.duty  # support progress in [0, 1)
        ramp_in = np.clip(sigma / p.load_ramp, 0.0, 1.0)
        ramp_out = np.clip((1.0 - sigma) / p.load_ramp, 0.0, 1.0)
        ramp = np.where(self.has_swung, ramp_in, 1.0) * ramp_out
        in_window = sigma >= 0.0
        return np.where(self.swinging, 0.0, np.where(in_window, ramp, 1.0))

    def _targets(self) -> FootTargets:
        return FootTargets(
            position=body_to_leg(self.foot, self.hips),
            velocity=self.foot_vel * _FLIP,
            acceleration=self.foot_acc * _FLIP,
            position_body=self.foot.copy(),
            stance=~self.swinging,
            cycle_phase=self.phase.copy(),
            load_weight=self.load_weight(),
            speed=self.speed.copy(),
        )


# --- posture --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class PostureParams:
    """Gains of the posture correction and its limits.

    Height: ``u_h = kp_height e_h + ki_height int(e_h)`` with ``e_h = h_nominal - h`` (m).
    Pitch: ``u_pitch = kp_pitch theta + ki_pitch int(theta) + kd_pitch theta'`` on the measured
    pitch (rad, target 0) and its rate (rad/s, the gyro); roll the same with the ``*_roll``
    gains. ``kp_*`` are dimensionless (1: the reference moves by the whole measured error),
    ``ki_*`` in 1/s, ``kd_*`` in s. Every shift is clipped to ``max_shift`` (m) and the
    integrators stop while it is.

    Roll gets rate damping only by default (``kd_roll``): the legs are planar chains in
    vertical x-z planes with no hip-roll joint, so with the feet planted the body cannot roll
    about its own axis without the hips moving sideways, which the legs cannot do (near the
    neutral point the coxa has no lever on the foot). A roll angle only comes from contact
    compliance or slip, and extending the legs of one side against it pushes on the structure:
    measured, roll gains kp 0.5, ki 2 make the robot fall sideways while standing on some
    seeds, while damping the roll rate from the gyro removes the sideways sway that the
    alternating tripods excite (docs/hexapod_walking.md). Pitch, in the legs' plane, and height
    get the PI.
    """

    kp_height: float = 0.5
    ki_height: float = 2.0  # 1/s
    kp_pitch: float = 0.5
    ki_pitch: float = 2.0  # 1/s
    kd_pitch: float = 0.0  # s
    kp_roll: float = 0.0
    ki_roll: float = 0.0  # 1/s
    kd_roll: float = 0.1  # s
    max_shift: float = 0.1  # m

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ValueError(f"PostureParams.{f.name} must be finite and >= 0, got {value!r}")


class PostureController:
    """Shift of the feet along each leg's z (paper, down: > 0 extends the leg and pushes the
    body up) from the body height and the IMU's roll and pitch.

    ``dz_i = u_h + x_i u_pitch - y_i u_roll`` with (x_i, y_i) the hip in the body frame: a nose
    down pitch (> 0) extends the front legs and shortens the rear ones; a roll lifting the left
    side (> 0) shortens the left legs. The shift applies to every foot: stance feet push the
    body, and swing feet touch down where the stance feet stand, so a leg's reference does not
    jump at touchdown.

    Args:
        params: gains and limits.
        hips: (6, 3) hip positions in the body frame (:func:`hip_positions`).
        nominal_height: target torso height above the ground, m (:func:`nominal_body_height`).
    """

    def __init__(self, params: PostureParams, hips: np.ndarray, nominal_height: float):
        self.params = params
        self.hips = np.asarray(hips, dtype=float)
        self.nominal_height = float(nominal_height)
        self.reset()

    def reset(self) -> None:
        """Zero the integrators and the shift."""
        self.integral = np.zeros(3)  # (height m s, roll rad s, pitch rad s)
        self.shift = np.zeros(N_LEGS)

    def _shift(self, u: np.ndarray) -> np.ndarray:
        return u[0] + self.hips[:, 0] * u[2] - self.hips[:, 1] * u[1]

    def update(
        self,
        dt: float,
        height: float,
        roll: float,
        pitch: float,
        roll_rate: float = 0.0,
        pitch_rate: float = 0.0,
    ) -> np.ndarray:
        """One tick: errors -> PID -> per-leg shift (6,), m (also kept in :attr:`shift`).

        ``height`` in m (NaN when no leg is in stance: the height term and integrator pause),
        ``roll``, ``pitch`` in rad (:func:`attitude_from_quaternion`), their rates in rad/s
        (the gyro's body x and y components at small angles).
        """
        p = self.params
        e = np.array([self.nominal_height - height, roll, pitch])
        if math.isnan(height):
            e[0] = 0.0
        kp = np.array([p.kp_height, p.kp_roll, p.kp_pitch])
        ki = np.array([p.ki_height, p.ki_roll, p.ki_pitch])
        damping = np.array([0.0, p.kd_roll * roll_rate, p.kd_pitch * pitch_rate])
        trial = self.integral + e * dt
        shift = self._shift(kp * e + ki * trial + damping)
        if np.all(np.abs(shift) <= p.max_shift):
            self.integral = trial
        else:  # anti-windup: keep the integrators where they were
            shift = self._shift(kp * e + ki * self.integral + damping)
        self.shift = np.clip(shift, -p.max_shift, p.max_shift)
        return self.shift.copy()


# --- load sharing ---------------------------------------------------------------------------------
def share_load(weight: float, load_weight, feet_xy, com_xy=(0.0, 0.0)) -> np.ndarray:
    """Vertical force (6,) N each foot carries so that, together, they hold ``weight``.

    Minimises ``sum F_i^2 / w_i`` over the legs with load weight ``w_i > 0`` subject to
    ``sum F_i = weight`` and ``sum F_i (x_i, y_i) = weight * com_xy`` (no net moment about the
    centre of mass, feet ``feet_xy`` (6, 2) and ``com_xy`` in the body frame, m). A leg
    whose weight ramps to 0 hands its load over smoothly. If the balance needs a pulling foot
    (centre of mass outside the support) the negative forces are set to 0 and the rest scaled
    back to ``weight``; with one or two supporting legs only the sum is kept. No leg in support:
    zeros (nothing carries the body).
    """
    w = np.clip(np.asarray(load_weight, dtype=float), 0.0, None)
    feet_xy = np.asarray(feet_xy, dtype=float)
    if w.shape != (N_LEGS,) or feet_xy.shape != (N_LEGS, 2):
        raise ValueError(
            f"load_weight must be (6,) and feet_xy (6, 2), got {w.shape} and {feet_xy.shape}"
        )
    if not (math.isfinite(weight) and weight >= 0):
        raise ValueError(f"weight must be finite and >= 0, got {weight!r}")
    total = w.sum()
    if total <= 0.0:
        return np.zeros(N_LEGS)
    forces = weight * w / total
    if np.count_nonzero(w) >= 3:
        a = np.vstack([np.ones(N_LEGS), feet_xy.T])  # (3, 6)
        b = weight * np.array([1.0, com_xy[0], com_xy[1]])
        adat = (a * w) @ a.T
        if np.linalg.cond(adat) < 1e8:
            forces = w * (a.T @ np.linalg.solve(adat, b))
    if np.any(forces < 0.0):
        forces = np.clip(forces, 0.0, None)
        forces *= weight / forces.sum()
    return forces


# --- the open-loop plan of an episode -------------------------------------------------------------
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
    can plan every episode at reset (a 21 s episode: see ``eval/bench.py``).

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
    _plan_kernel(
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


# --- the compiled plan (scalar forms of GaitGenerator.step, load_weight and share_load) -----------
_jit = numba.njit(cache=True, nogil=True)


@_jit
def _sinc(x):
    y = math.pi * (x if x != 0.0 else 1.0e-20)  # as np.sinc
    return math.sin(y) / y


@_jit
def _flow_xy(px, py, vx, vy, w, s):
    """planar_flow of one point: (x, y) after s s."""
    th = w * s
    big_s = s * _sinc(th / math.pi)
    big_c = s * math.sin(th / 2.0) * _sinc(th / (2.0 * math.pi))
    dx = big_s * vx - big_c * vy
    dy = big_c * vx + big_s * vy
    qx, qy = px - dx, py - dy
    c, sn = math.cos(th), math.sin(th)
    return c * qx + sn * qy, -sn * qx + c * qy


@_jit
def _set_ground_point(foot, vel, acc, leg, x, y, z, vx, vy, w):
    """A ground point at (x, y, z) with its velocity and acceleration (_ground_point_rates)."""
    foot[leg, 0], foot[leg, 1], foot[leg, 2] = x, y, z
    v0 = -vx + w * y
    v1 = -vy - w * x
    vel[leg, 0], vel[leg, 1], vel[leg, 2] = v0, v1, 0.0
    acc[leg, 0], acc[leg, 1], acc[leg, 2] = w * v1, -w * v0, 0.0


@_jit
def _quintic_xy(p0, v0, a0, p1, v1, a1, duration, s):
    """_quintic then _quintic_eval of one coordinate: (pos, vel, acc) at s."""
    T = duration
    v0, v1, a0, a1 = v0 * T, v1 * T, a0 * T * T, a1 * T * T
    c0, c1, c2 = p0, v0, a0 / 2.0
    d = p1 - (c0 + c1 + c2)
    dv = v1 - (c1 + 2.0 * c2)
    da = a1 - 2.0 * c2
    c3 = 10.0 * d - 4.0 * dv + 0.5 * da
    c4 = -15.0 * d + 7.0 * dv - da
    c5 = 6.0 * d - 3.0 * dv + 0.5 * da
    pos = c0 + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5))))
    vel = c1 + s * (2 * c2 + s * (3 * c3 + s * (4 * c4 + s * 5 * c5)))
    acc = 2 * c2 + s * (6 * c3 + s * (12 * c4 + s * 20 * c5))
    return pos, vel / duration, acc / duration**2


@_jit
def _share_load_into(weight, w, foot, out):
    """share_load(weight, w, foot[:, :2]) into ``out`` (com at the origin)."""
    n = w.shape[0]
    total = 0.0
    nonzero = 0
    for i in range(n):
        w[i] = max(w[i], 0.0)
        total += w[i]
        if w[i] != 0.0:
            nonzero += 1
    if total <= 0.0:
        out[:] = 0.0
        return
    for i in range(n):
        out[i] = weight * w[i] / total
    if nonzero >= 3:
        a = np.empty((3, n))
        for i in range(n):
            a[0, i], a[1, i], a[2, i] = 1.0, foot[i, 0], foot[i, 1]
        adat = (a * w) @ a.T
        if np.linalg.cond(adat) < 1e8:
            lam = np.linalg.solve(adat, np.array([weight, 0.0, 0.0]))
            for i in range(n):
                out[i] = w[i] * (a[0, i] * lam[0] + a[1, i] * lam[1] + a[2, i] * lam[2])
    negative = False
    for i in range(n):
        if out[i] < 0.0:
            negative = True
    if negative:
        total = 0.0
        for i in range(n):
            out[i] = max(out[i], 0.0)
            total += out[i]
        scale = weight / total
        for i in range(n):
            out[i] *= scale


@_jit
def _plan_kernel(
    p,
    offsets,
    neutral,
    command,
    position,
    velocity,
    acceleration,
    stance,
    cycle_out,
    load,
    speed_out,
):
    """GaitGenerator reset + step per row, its load weights and share_load; see plan_walk.

    ``p``: stand_time, period, duty, acceleration, yaw_acceleration, lift_height, smooth (1/0),
    load_ramp, weight, dt."""
    stand, period, duty = p[0], p[1], p[2]
    lim_xy, lim_w, lift, smooth, load_ramp, weight, dt = p[3], p[4], p[5], p[6], p[7], p[8], p[9]
    swing_time = (1.0 - duty) * period
    support_time = duty * period
    swing_end = 1.0 - duty
    n_legs = offsets.shape[0]
    foot = neutral.copy()
    fvel = np.zeros((n_legs, 3))
    facc = np.zeros((n_legs, 3))
    before = np.empty((n_legs, 3))
    swinging = np.zeros(n_legs, dtype=np.bool_)
    has_swung = np.zeros(n_legs, dtype=np.bool_)
    phase = offsets.copy()
    new_phase = np.empty(n_legs)
    s_prog = np.zeros(n_legs)
    target = np.zeros((n_legs, 3))
    tvel = np.zeros((n_legs, 3))
    tacc = np.zeros((n_legs, 3))
    z_level = foot[:, 2].copy()
    speed = np.zeros(3)
    limits = np.array([lim_xy, lim_xy, lim_w])
    wts = np.empty(n_legs)
    time = 0.0
    walking = False
    ramp_time = load_ramp * support_time
    for k in range(position.shape[0]):
        if k > 0:  # GaitGenerator.step(dt)
            time += dt
            walk_now = time > stand + 1e-12
            if walk_now:
                for j in range(3):
                    lim = limits[j] * dt
                    speed[j] += min(max(command[j] - speed[j], -lim), lim)
            vx, vy, w = speed[0], speed[1], speed[2]
            before[:] = foot
            for leg in range(n_legs):
                if not swinging[leg]:
                    x, y = _flow_xy(foot[leg, 0], foot[leg, 1], vx, vy, w, dt)
                    _set_ground_point(foot, fvel, facc, leg, x, y, foot[leg, 2], vx, vy, w)
            if walk_now:
                start = not walking
                walking = True
                any_swing = False
                for leg in range(n_legs):
                    new_phase[leg] = ((time - stand) / period + offsets[leg]) % 1.0
                    if start:
                        wrapped = offsets[leg] == 0.0
                    else:
                        wrapped = new_phase[leg] < phase[leg] - 0.5
                    if wrapped and not swinging[leg]:  # lift-off, a fraction of this tick ago
                        since = min(new_phase[leg] * period, dt)
                        x, y = _flow_xy(before[leg, 0], before[leg, 1], vx, vy, w, dt - since)
                        _set_ground_point(foot, fvel, facc, leg, x, y, before[leg, 2], vx, vy, w)
                        z_level[leg] = before[leg, 2]
                        s_prog[leg] = 0.0
                        swinging[leg] = True
                        has_swung[leg] = True
                    phase[leg] = new_phase[leg]
                    any_swing = any_swing or swinging[leg]
                if any_swing:
                    for leg in range(n_legs):
                        if not swinging[leg]:
                            continue
                        s_new = min(new_phase[leg] / swing_end, 1.0)
                        # GaitGenerator._swing_to for this leg
                        s0 = s_prog[leg]
                        t_left = (1.0 - s0) * swing_time
                        if s0 <= 1.0 - _FREEZE:
                            at = np.empty(3)
                            for j in range(3):
                                lim = limits[j] * t_left
                                at[j] = speed[j] + min(max(command[j] - speed[j], -lim), lim)
                            x, y = _flow_xy(
                                neutral[leg, 0],
                                neutral[leg, 1],
                                at[0],
                                at[1],
                                at[2],
                                -support_time / 2.0,
                            )
                            _set_ground_point(
                                target, tvel, tacc, leg, x, y, neutral[leg, 2], at[0], at[1], at[2]
                            )
                        remaining = max((1.0 - s0) * swing_time, 1e-9)
                        local = min(max((s_new - s0) / max(1.0 - s0, 1e-12), 0.0), 1.0)
                        for j in range(2):
                            if smooth > 0.5:
                                pos, vel, acc = _quintic_xy(
                                    foot[leg, j],
                                    fvel[leg, j],
                                    facc[leg, j],
                                    target[leg, j],
                                    tvel[leg, j],
                                    tacc[leg, j],
                                    remaining,
                                    local,
                                )
                            else:
                                vel = (target[leg, j] - foot[leg, j]) / remaining
                                pos = foot[leg, j] + vel * local * remaining
                                acc = 0.0
                            foot[leg, j], fvel[leg, j], facc[leg, j] = pos, vel, acc
                        sz = s_new
                        if smooth > 0.5:
                            bump = 64.0 * sz**3.0 * (1 - sz) ** 3.0
                            dbump = 192.0 * sz**2.0 * (1 - sz) ** 2.0 * (1 - 2 * sz)
                            ddbump = 384.0 * sz * (1 - sz) * (1 - 5 * sz + 5 * sz**2.0)
                        else:
                            bump = math.sin(math.pi * sz)
                            dbump = math.pi * math.cos(math.pi * sz)
                            ddbump = -(math.pi**2) * math.sin(math.pi * sz)
                        foot[leg, 2] = z_level[leg] + lift * bump
                        fvel[leg, 2] = lift * dbump / swing_time
                        facc[leg, 2] = lift * ddbump / swing_time**2
                        if s_new >= 1.0:  # touchdown exactly on the plan's end
                            for j in range(3):
                                foot[leg, j] = target[leg, j]
                                fvel[leg, j] = tvel[leg, j]
                                facc[leg, j] = tacc[leg, j]
                            foot[leg, 2] = z_level[leg]
                            fvel[leg, 2] = 0.0
                            facc[leg, 2] = 0.0
                        s_prog[leg] = s_new
                    for leg in range(n_legs):
                        if swinging[leg] and new_phase[leg] >= swing_end:
                            # the rest of the tick after touchdown is support
                            s = (new_phase[leg] - swing_end) * period
                            x, y = _flow_xy(foot[leg, 0], foot[leg, 1], vx, vy, w, s)
                            _set_ground_point(foot, fvel, facc, leg, x, y, foot[leg, 2], vx, vy, w)
                            swinging[leg] = False
        # GaitGenerator.load_weight
        for leg in range(n_legs):
            if not walking:
                if ramp_time == 0.0:
                    wts[leg] = 1.0
                elif offsets[leg] == 0.0:
                    wts[leg] = min(max((stand - time) / ramp_time, 0.0), 1.0)
                else:
                    wts[leg] = 1.0
            elif load_ramp == 0.0:
                wts[leg] = 0.0 if swinging[leg] else 1.0
            elif swinging[leg]:
                wts[leg] = 0.0
            else:
                sigma = (phase[leg] - (1.0 - duty)) / duty
                if sigma >= 0.0:
                    ramp_in = min(max(sigma / load_ramp, 0.0), 1.0)
                    ramp_out = min(max((1.0 - sigma) / load_ramp, 0.0), 1.0)
                    wts[leg] = (ramp_in if has_swung[leg] else 1.0) * ramp_out
                else:
                    wts[leg] = 1.0
        _share_load_into(weight, wts, foot, load[k])
        for leg in range(n_legs):
            for j in range(3):
                position[k, leg, j] = foot[leg, j]
                velocity[k, leg, j] = fvel[leg, j]
                acceleration[k, leg, j] = facc[leg, j]
            stance[k, leg] = not swinging[leg]
            cycle_out[k, leg] = phase[leg]
        for j in range(3):
            speed_out[k, j] = speed[j]
