"""The gait generator: foot references of the six legs planned in the body frame, tick by tick.

The readable numpy form of the walk plan (:class:`GaitGenerator`, stateful, stepped by ``dt``,
pure numpy): the oracle that :func:`hexapod_env.body_plan.plan_walk`'s compiled plan
(:mod:`hexapod_env.compiled.walk_plan`) is tested against, and a generator a Python prototype
can step with a command that changes on the way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hexapod_env.body_frames import (
    AXIS_FLIP,
    N_LEGS,
    body_to_leg,
    ground_point_rates,
    hip_positions,
    neutral_footholds,
    planar_flow,
)
from hexapod_env.gait import (
    FOOTHOLD_SIGNS,
    SWING_FREEZE,
    WalkParams,
    gait_phase_offsets,
    lift_bump,
)
from hexapod_env.robot import BodyParams, LegParams

__all__ = ["FootTargets", "GaitGenerator"]


def _blended(p0, v0, p1, v1, remaining, elapsed, blend, t):
    """The ``"paper"`` swing with its blends (``WalkParams.swing_blend``), each axis: over the
    first ``blend`` s a constant acceleration from the lift-off velocity to a constant speed,
    over the last ``blend`` s one from that speed onto the touchdown velocity ``v1`` (the speed
    chosen so the foot still ends on ``p1``); once inside the landing blend, the cubic from
    (``p0``, ``v0``) to (``p1``, ``v1``) over ``remaining`` (the constant-acceleration remainder
    itself for a steady command, and still landing right when the command changes). ``p0, v0,
    p1, v1``: m, m/s; ``remaining``, ``elapsed``, ``t``: s (the swing time left and gone, the
    time to evaluate at from now); ``blend``: s, at most half the swing; all broadcast
    together.

    Returns (pos, vel, acc) ``t`` s on."""
    before = remaining > blend * (1.0 + 1e-9)  # the constant-speed part is still ahead
    b_in = np.maximum(blend - elapsed, 0.0)  # what is left of the lift-off blend
    vc = (p1 - p0 - 0.5 * v0 * b_in - 0.5 * v1 * blend) / np.where(
        before, remaining - 0.5 * b_in - 0.5 * blend, 1.0
    )
    a_in = np.where(b_in > 0.0, (vc - v0) / np.where(b_in > 0.0, b_in, 1.0), 0.0)
    a_out = (v1 - vc) / blend
    t1 = np.minimum(t, b_in)
    t2 = np.minimum(np.maximum(t - b_in, 0.0), remaining - blend - b_in)
    u = np.maximum(t - (remaining - blend), 0.0)
    pos_c = p0 + v0 * t1 + 0.5 * a_in * t1 * t1 + vc * (t2 + u) + 0.5 * a_out * u * u
    ramp_in, ramp_out = t < b_in, u > 0.0
    vel_c = np.where(ramp_in, v0 + a_in * t, np.where(ramp_out, vc + a_out * u, vc))
    acc_c = np.where(ramp_in, a_in, np.where(ramp_out, a_out, 0.0))
    # inside the landing blend: the cubic Hermite to the touchdown point
    h = np.maximum(remaining, 1e-12)
    c2 = (3.0 * (p1 - p0) - (2.0 * v0 + v1) * h) / (h * h)
    c3 = (-2.0 * (p1 - p0) + (v0 + v1) * h) / (h * h * h)
    pos_h = p0 + v0 * t + c2 * t * t + c3 * t * t * t
    vel_h = v0 + 2.0 * c2 * t + 3.0 * c3 * t * t
    acc_h = 2.0 * c2 + 6.0 * c3 * t
    return (
        np.where(before, pos_c, pos_h),
        np.where(before, vel_c, vel_h),
        np.where(before, acc_c, acc_h),
    )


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
      ``lift_height`` (:func:`hexapod_env.gait.lift_bump`). ``"smooth"``: a quintic in x, y;
      ``"paper"``: constant speed (with ``swing_blend``, reached from the lift-off velocity and
      left for the touchdown velocity at constant accelerations). Re-planned every tick from
      the current state (see :meth:`_swing_to`), so a changed command still lands right.

    A leg whose phase is in its swing window when walking starts skips that swing (stays down
    until its next lift-off), so the robot never starts with a foot in mid-air.

    Args:
        params: the walk (gait, speed, timing).
        body: body geometry (the hips' positions).
        leg: leg geometry (the foot radius of the nominal height).
    """

    def __init__(
        self,
        params: WalkParams = WalkParams(),  # noqa: B008  (frozen)
        body: BodyParams = BodyParams(),
        leg: LegParams = LegParams(),
    ):
        self.params = params
        self.body = body
        self.leg = leg
        self.hips = hip_positions(body)
        self.offsets = gait_phase_offsets(params.gait)
        self.neutral = neutral_footholds(
            params.foot_depth, params.foothold_offset, body, FOOTHOLD_SIGNS
        )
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
        self.holding = np.zeros(N_LEGS, dtype=bool)  # stand_still: legs kept down

    def set_command(
        self,
        forward_speed: float | None = None,
        yaw_rate: float | None = None,
        lateral_speed: float | None = None,
    ):
        """New commanded velocity, approached at the acceleration limits from now on (the
        swings replan to it: no foot reference jumps)."""
        if lateral_speed is not None:
            if not math.isfinite(lateral_speed):
                raise ValueError(f"lateral_speed must be finite, got {lateral_speed!r}")
            self.command[1] = lateral_speed
        if forward_speed is not None:
            if not math.isfinite(forward_speed):
                raise ValueError(f"forward_speed must be finite, got {forward_speed!r}")
            self.command[0] = forward_speed
        if yaw_rate is not None:
            if not math.isfinite(yaw_rate):
                raise ValueError(f"yaw_rate must be finite, got {yaw_rate!r}")
            self.command[2] = yaw_rate

    def _ramped(self, speed: np.ndarray, t: float) -> np.ndarray:
        """The body twist ``t`` s from ``speed`` on the way to the command
        (``WalkParams.ramp``: per axis at its limit, or along the line to the command)."""
        p = self.params
        limits = np.array([p.acceleration, p.acceleration, p.yaw_acceleration]) * t
        gap = self.command - speed
        if p.ramp == "axes":
            return speed + np.clip(gap, -limits, limits)
        scale = 1.0
        for j in range(3):
            if abs(gap[j]) > limits[j]:
                scale = min(scale, limits[j] / abs(gap[j]))
        return speed + gap * scale

    def _touchdown(self, speed):
        """Touchdown points, velocities and accelerations (6, 3) for the body twist ``speed``
        ((vx, vy, w), or (6, 3): one per leg)."""
        p = self.params
        speed = np.asarray(speed, dtype=float)
        v_b, w_b = speed[..., :2], speed[..., 2]
        target = planar_flow(self.neutral, v_b, w_b, -p.support_time / 2.0)
        v, a = ground_point_rates(target, v_b, w_b)
        return target, v, a

    def step(self, dt: float) -> FootTargets:
        """Advance the plan by ``dt`` s and return the references at the new time."""
        if not (math.isfinite(dt) and dt > 0):
            raise ValueError(f"dt must be finite and > 0, got {dt!r}")
        p = self.params
        self.time += dt
        walking = self.time > p.stand_time + 1e-12
        self._held = p.stand_still and bool(np.any(self.holding))
        if walking and not self._held:
            self.speed = self._ramped(self.speed, dt)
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
        if p.stand_still and not start:
            idle = bool(np.all(self.command == 0.0) and np.all(self.speed == 0.0))
            if p.load_ramp > 0.0:  # entering the end of its support
                hold_from = 1.0 - p.load_ramp
                sigma0 = (self.phase - swing_end) / p.duty
                sigma1 = (new_phase - swing_end) / p.duty
                crossing = (sigma0 < hold_from) & (hold_from <= sigma1)
            else:
                crossing = wrapped
            crossing &= ~self.swinging
            self.holding = np.where(crossing, idle, self.holding)
        lift = wrapped & ~self.swinging & ~self.holding
        if np.any(lift):
            # the foot's state at the lift-off instant, a fraction of this tick ago
            since = np.minimum(new_phase * p.cycle, dt)
            at_lift = planar_flow(before, v_b, w_b, dt - since)
            vel, acc = ground_point_rates(at_lift, v_b, w_b)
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
        vel, acc = ground_point_rates(moved, self.speed[:2], self.speed[2])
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
        t_left = (1.0 - s0) * T
        if getattr(self, "_held", False):  # the body waits for the held legs: no ramp yet
            at_touchdown = np.stack([self.speed for _ in t_left])
        else:
            at_touchdown = np.stack([self._ramped(self.speed, t) for t in t_left])
        replan = legs & (s0 <= 1.0 - SWING_FREEZE)
        if np.any(replan):
            self._target[:, replan] = np.stack(self._touchdown(at_touchdown))[:, replan]
        target, v1, a1 = self._target
        s0 = self._s
        remaining = np.maximum((1.0 - s0) * T, 1e-9)[:, None]
        local = np.clip((s_new - s0) / np.maximum(1.0 - s0, 1e-12), 0.0, 1.0)[:, None]
        if p.shape == "smooth":
            coef = _quintic(self.foot, self.foot_vel, self.foot_acc, target, v1, a1, remaining)
            pos, vel, acc = _quintic_eval(coef, local, remaining)
        elif p.swing_blend > 0.0:  # from and onto the ground's velocity, constant between
            pos, vel, acc = _blended(
                self.foot,
                self.foot_vel,
                target,
                v1,
                remaining,
                (s0 * T)[:, None],
                p.swing_blend * T,
                local * remaining,
            )
        else:  # constant speed to the touchdown point
            vel = (target - self.foot) / remaining
            pos = self.foot + vel * local * remaining
            acc = np.zeros_like(pos)
        sz = np.minimum(s_new / (1.0 - p.touchdown_lead), 1.0)  # the lift ends first
        Tz = T * (1.0 - p.touchdown_lead)
        bump, dbump, ddbump = lift_bump(sz, p.shape, p.lift_profile)
        H = p.lift_height
        pos[:, 2] = self._z_level + H * bump
        vel[:, 2] = H * dbump / Tz
        acc[:, 2] = H * ddbump / Tz**2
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
        in_window = (sigma >= 0.0) & ~self.holding
        return np.where(self.swinging, 0.0, np.where(in_window, ramp, 1.0))

    def _targets(self) -> FootTargets:
        return FootTargets(
            position=body_to_leg(self.foot, self.hips),
            velocity=self.foot_vel * AXIS_FLIP,
            acceleration=self.foot_acc * AXIS_FLIP,
            position_body=self.foot.copy(),
            stance=~self.swinging,
            cycle_phase=self.phase.copy(),
            load_weight=self.load_weight(),
            speed=self.speed.copy(),
        )
