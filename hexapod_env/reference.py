"""Foot reference generator: homing, then steps of swing and support (paper Fig. 2, 11; Sec. 6-7).

Everything is in the leg's paper frame (z down). The timeline follows the paper's Sec. 7: the
leg homes in the first second and holds until 2 s; each 7 s step is a 3 s swing (the foot lifts
on a half-wave and moves forward; [2-5 s] in the paper), a 1 s touchdown dwell with the foot
still on the ground ([5-6 s], "reached the vertical reference position to allow the robot leg to
support the robot's weight"), and a 3 s support stroke, a straight line on the ground backwards
([6-9 s]). OX is the trapezoid of Fig. 11, OY is zero, OZ is the lift bump. Three steps: 23 s.

Two shapes:

* ``"paper"``: constant-speed ramps (the trapezoid's straight flanks), a half-sine lift and a
  linear homing. Position is continuous; velocity jumps at every phase change (lift-off,
  touchdown, start and end of the stroke), exactly the "sharp changes of direction" the paper
  blames for its error spikes. (The half-ellipse of Fig. 2 is drawn as a half-sine *in time*:
  a half-ellipse traversed at constant forward speed would need infinite vertical speed at
  lift-off.)
* ``"smooth"``: every segment is a quintic (minimum-jerk) blend and the lift is the bump
  ``64 s^3 (1 - s)^3``, so position, velocity and acceleration are continuous (C2): the reference
  without sharp corners that the paper names as future work.

Phases (ground truth, from the timeline, not from sensors): :class:`Phase`. ``HOMING`` is the
paper's "stable state" input of the switching block (Sec. 6). ``SUPPORT`` spans the dwell and
the stroke (the foot is on the ground); ``SWING`` the lift.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

from hexapod_env.robot import GROUND_Z

__all__ = [
    "REFERENCE_SHAPES",
    "FootReference",
    "GaitParams",
    "Phase",
    "ReferenceSample",
    "tripod_phase_offsets",
]

REFERENCE_SHAPES = ("paper", "smooth")


class Phase(enum.IntEnum):
    """Ground-truth motion phase of a foot reference."""

    HOMING = 0
    SWING = 1
    SUPPORT = 2


@dataclass(frozen=True)
class GaitParams:
    """Timing and geometry of the foot reference. Times in s, lengths in m (paper frame).

    ``duty_factor`` is the fraction of the period the foot is on the ground (dwell + stroke);
    ``touchdown_dwell`` of it is spent still, right after touchdown. Defaults reproduce the
    paper's 3-step experiment (Sec. 7): homing 2 s, period 7 s (swing 3 s, dwell 1 s, stroke 3 s).
    The paper gives no step length or lift height; 0.3 m and 0.1 m are a moderate stride for a
    1.3 m leg standing at 1.1 m.
    """

    step_length: float = 0.30  # m, OX stroke, centred on x_center
    lift_height: float = 0.10  # m, top of the swing above the ground
    period: float = 7.0  # s, one step
    duty_factor: float = 4.0 / 7.0  # support (dwell + stroke) fraction of the period
    touchdown_dwell: float = 1.0  # s, still on the ground after touchdown
    homing_time: float = 2.0  # s, homing (moving in its first half, then holding)
    n_steps: int = 3
    ground_z: float = GROUND_Z  # m, z of the foot on the ground
    x_center: float = 0.0  # m, middle of the stroke
    shape: str = "paper"

    def __post_init__(self) -> None:
        positive = ("period", "homing_time", "lift_height", "step_length")
        for name in positive:
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"GaitParams.{name} must be finite and > 0, got {value!r}")
        for name in ("touchdown_dwell", "x_center", "ground_z"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"GaitParams.{name} must be finite")
        if not 0.0 < self.duty_factor < 1.0:
            raise ValueError(f"GaitParams.duty_factor must be in (0, 1), got {self.duty_factor!r}")
        if not 0.0 <= self.touchdown_dwell < self.support_time:
            raise ValueError(
                f"GaitParams.touchdown_dwell must be in [0, support time {self.support_time:g} s),"
                f" got {self.touchdown_dwell!r}"
            )
        if not (isinstance(self.n_steps, int) and self.n_steps >= 0):
            raise ValueError(f"GaitParams.n_steps must be an int >= 0, got {self.n_steps!r}")
        if self.shape not in REFERENCE_SHAPES:
            raise ValueError(
                f"GaitParams.shape must be one of {REFERENCE_SHAPES}, got {self.shape!r}"
            )
        if self.lift_height >= self.ground_z:
            raise ValueError("GaitParams.lift_height must be smaller than ground_z")

    @property
    def swing_time(self) -> float:
        return (1.0 - self.duty_factor) * self.period

    @property
    def support_time(self) -> float:
        return self.duty_factor * self.period

    @property
    def stroke_time(self) -> float:
        """Time of the moving part of the support (after the dwell)."""
        return self.support_time - self.touchdown_dwell

    @property
    def duration(self) -> float:
        """Homing plus all steps, s."""
        return self.homing_time + self.n_steps * self.period

    @property
    def rear_point(self) -> np.ndarray:
        return np.array([self.x_center - self.step_length / 2, 0.0, self.ground_z])

    @property
    def front_point(self) -> np.ndarray:
        return np.array([self.x_center + self.step_length / 2, 0.0, self.ground_z])


@dataclass(frozen=True)
class ReferenceSample:
    """Reference at one or many instants: arrays (..., 3) in m, m/s, m/s^2; ``phase`` (...)."""

    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    phase: np.ndarray
    cycle_phase: np.ndarray
    """Position in the step cycle in [0, 1) (0 at lift-off); 0 during homing."""


def _quintic_coefficients(p0, v0, a0, p1, v1, a1, duration):
    """Coefficients c (6, ...) of p(s) = sum c_k s^k, s = t / duration, matching position,
    velocity and acceleration at both ends (velocities per second, converted to per-s)."""
    T = duration
    v0, v1, a0, a1 = v0 * T, v1 * T, a0 * T * T, a1 * T * T
    c0, c1, c2 = p0, v0, a0 / 2.0
    d = p1 - (c0 + c1 + c2)
    dv = v1 - (c1 + 2.0 * c2)
    da = a1 - 2.0 * c2
    c3 = 10.0 * d - 4.0 * dv + 0.5 * da
    c4 = -15.0 * d + 7.0 * dv - da
    c5 = 6.0 * d - 3.0 * dv + 0.5 * da
    return np.stack([c0, c1, c2, c3, c4, c5])


def _quintic_eval(coef, s, duration):
    """Position, velocity, acceleration of the quintic at s in [0, 1] (broadcast over s)."""
    s = s[..., None]
    c0, c1, c2, c3, c4, c5 = coef
    pos = c0 + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5))))
    vel = c1 + s * (2 * c2 + s * (3 * c3 + s * (4 * c4 + s * 5 * c5)))
    acc = 2 * c2 + s * (6 * c3 + s * (12 * c4 + s * 20 * c5))
    return pos, vel / duration, acc / duration**2


def _min_jerk(s):
    """Minimum-jerk blend 0 -> 1 over s in [0, 1] and its first two s-derivatives."""
    return (
        s**3 * (10 - 15 * s + 6 * s**2),
        30 * s**2 * (1 - s) ** 2,
        60 * s * (1 - s) * (1 - 2 * s),
    )


class FootReference:
    """The foot trajectory of one leg: ``sample(t)`` gives position, velocity, acceleration, phase.

    Args:
        gait: timing and geometry.
        start: foot position at t = 0 (where homing starts), paper frame, m. Default: straight
            below the hip, ``lift_height`` above the ground.
        phase_offset: fraction of a period by which this leg's step cycle leads (0 for the
            paper's single leg; see :func:`tripod_phase_offsets`). The leg homes to the point
            of its cycle at the end of homing.
    """

    def __init__(self, gait: GaitParams = GaitParams(), start=None, phase_offset: float = 0.0):
        if not math.isfinite(phase_offset):
            raise ValueError("phase_offset must be finite")
        self.gait = gait
        self.phase_offset = float(phase_offset) % 1.0
        if start is None:
            start = np.array([gait.x_center, 0.0, gait.ground_z - gait.lift_height])
        self.start = np.asarray(start, dtype=float)
        if self.start.shape != (3,) or not np.all(np.isfinite(self.start)):
            raise ValueError(f"start must be a finite 3-vector, got {start!r}")
        t_home = np.array([gait.homing_time])
        p1, v1, a1 = (x[0] for x in self._cycle(t_home)[:3])
        self._home_end = (p1, v1, a1)
        self._homing_move = gait.homing_time / 2.0
        if gait.shape == "smooth":
            # move during the first half, hold during the second: the hold needs v = a = 0 at
            # the end unless the cycle starts moving, in which case blend over the whole homing
            if np.allclose(v1, 0.0) and np.allclose(a1, 0.0):
                self._homing_move = gait.homing_time / 2.0
            else:
                self._homing_move = gait.homing_time
            self._homing_coef = _quintic_coefficients(
                self.start, np.zeros(3), np.zeros(3), p1, v1, a1, self._homing_move
            )

    @property
    def duration(self) -> float:
        return self.gait.duration

    def _cycle(self, t):
        """Stepping part at times t (>= homing_time): position, velocity, acceleration, phase."""
        g = self.gait
        L, H = g.step_length, g.lift_height
        # after the last step a leg holds still where its cycle is at the end of the gait
        elapsed = np.minimum(t - g.homing_time, g.n_steps * g.period)
        finished = (t - g.homing_time) >= g.n_steps * g.period
        tc = elapsed + self.phase_offset * g.period
        c = np.mod(tc, g.period)  # time within the cycle, [0, period)
        shape = (*t.shape, 3)
        pos = np.empty(shape)
        vel = np.zeros(shape)
        acc = np.zeros(shape)
        x0 = g.x_center - L / 2
        in_swing = c < g.swing_time
        in_dwell = (~in_swing) & (c < g.swing_time + g.touchdown_dwell)
        in_stroke = ~(in_swing | in_dwell)
        s_sw = np.clip(c / g.swing_time, 0.0, 1.0)
        s_st = np.clip((c - g.swing_time - g.touchdown_dwell) / g.stroke_time, 0.0, 1.0)
        if g.shape == "paper":
            sx_sw, dsx_sw, ddsx_sw = s_sw, np.ones_like(s_sw), np.zeros_like(s_sw)
            sx_st, dsx_st, ddsx_st = s_st, np.ones_like(s_st), np.zeros_like(s_st)
            lift = np.sin(math.pi * s_sw)
            dlift = math.pi * np.cos(math.pi * s_sw)
            ddlift = -(math.pi**2) * np.sin(math.pi * s_sw)
        else:
            sx_sw, dsx_sw, ddsx_sw = _min_jerk(s_sw)
            sx_st, dsx_st, ddsx_st = _min_jerk(s_st)
            lift = 64.0 * s_sw**3 * (1 - s_sw) ** 3
            dlift = 192.0 * s_sw**2 * (1 - s_sw) ** 2 * (1 - 2 * s_sw)
            ddlift = 384.0 * s_sw * (1 - s_sw) * (1 - 5 * s_sw + 5 * s_sw**2)
        T_sw, T_st = g.swing_time, g.stroke_time
        # swing: forward and up
        pos[..., 0] = np.where(in_swing, x0 + L * sx_sw, 0.0)
        vel[..., 0] = np.where(in_swing, L * dsx_sw / T_sw, 0.0)
        acc[..., 0] = np.where(in_swing, L * ddsx_sw / T_sw**2, 0.0)
        pos[..., 2] = np.where(in_swing, g.ground_z - H * lift, g.ground_z)
        vel[..., 2] = np.where(in_swing, -H * dlift / T_sw, 0.0)
        acc[..., 2] = np.where(in_swing, -H * ddlift / T_sw**2, 0.0)
        # dwell: still at the front point
        pos[..., 0] = np.where(in_dwell, x0 + L, pos[..., 0])
        # stroke: backward on the ground
        pos[..., 0] = np.where(in_stroke, x0 + L - L * sx_st, pos[..., 0])
        vel[..., 0] = np.where(in_stroke, -L * dsx_st / T_st, vel[..., 0])
        acc[..., 0] = np.where(in_stroke, -L * ddsx_st / T_st**2, acc[..., 0])
        pos[..., 1] = 0.0
        phase = np.where(in_swing, Phase.SWING, Phase.SUPPORT).astype(np.int8)
        cycle = c / g.period
        vel = np.where(finished[..., None], 0.0, vel)
        acc = np.where(finished[..., None], 0.0, acc)
        on_ground = pos[..., 2] >= g.ground_z - 1e-12
        phase = np.where(finished & on_ground, Phase.SUPPORT, phase).astype(np.int8)
        return pos, vel, acc, phase, cycle

    def sample(self, t) -> ReferenceSample:
        """Reference at time(s) ``t`` (s, scalar or array); t < 0 is treated as 0."""
        t = np.maximum(np.asarray(t, dtype=float), 0.0)
        if not np.all(np.isfinite(t)):
            raise ValueError("FootReference.sample: t must be finite")
        scalar = t.ndim == 0
        t = np.atleast_1d(t)
        g = self.gait
        pos, vel, acc, phase, cycle = self._cycle(np.maximum(t, g.homing_time))
        homing = t < g.homing_time
        if np.any(homing):
            s = np.clip(t / self._homing_move, 0.0, 1.0)
            p1 = self._home_end[0]
            if g.shape == "paper":
                hp = self.start + (p1 - self.start) * s[..., None]
                moving = (t < self._homing_move)[..., None]
                hv = np.where(moving, (p1 - self.start) / self._homing_move, 0.0)
                ha = np.zeros_like(hp)
            else:
                hp, hv, ha = _quintic_eval(self._homing_coef, s, self._homing_move)
                moving = (t < self._homing_move)[..., None]
                hp = np.where(moving, hp, p1)
                hv = np.where(moving, hv, self._home_end[1])
                ha = np.where(moving, ha, self._home_end[2])
            pos = np.where(homing[..., None], hp, pos)
            vel = np.where(homing[..., None], hv, vel)
            acc = np.where(homing[..., None], ha, acc)
            phase = np.where(homing, Phase.HOMING, phase).astype(np.int8)
            cycle = np.where(homing, 0.0, cycle)
        if scalar:
            return ReferenceSample(pos[0], vel[0], acc[0], phase[0], cycle[0])
        return ReferenceSample(pos, vel, acc, phase, cycle)

    def table(self, dt: float, duration: float | None = None) -> ReferenceSample:
        """The reference at t = 0, dt, 2 dt, ... up to ``duration`` (default: the whole gait)."""
        duration = self.duration if duration is None else duration
        n = round(duration / dt) + 1
        return self.sample(np.arange(n) * dt)


def tripod_phase_offsets(n_legs: int = 6) -> np.ndarray:
    """Cycle offsets of the alternating tripod for legs in
    :data:`hexapod_env.assets.HEXAPOD_LEG_PREFIXES` order (front_left, front_right, middle_left,
    middle_right, rear_left, rear_right): tripod A = {front_left, middle_right, rear_left} at 0,
    tripod B at 0.5. With a duty factor above 0.5 three or more feet are always down."""
    if n_legs != 6:
        raise ValueError(f"a tripod gait needs 6 legs, got {n_legs}")
    return np.array([0.0, 0.5, 0.5, 0.0, 0.0, 0.5])
