"""The body layer's velocity feedback: the walk tracks its commanded twist on leg odometry, so
what the legs' tracking errors add to (or take from) each stroke is measured and taken back.

The plan moves each support foot at the ground's velocity in the body frame,
``v_i = -v - w x p_i`` for the commanded body twist (v, w). The feet in fact move with their
tracking errors: a foot that touches down behind its reference catches up while it carries,
and the body walks that much faster (measured: ``paper`` backward, 12 % too fast with its feet
on the ground and barely slipping). Per tick the loop

* measures the twist error on **leg odometry**: for the feet planned in support whose force
  reading shows contact (``contact_force``), the mismatch between each foot's velocity in the
  body frame (the leg Jacobian times the joint speed readings) and its planned velocity is the
  velocity the body's twist error ``(dvx, dvy, dw)`` gives a foot fixed on the ground,
  ``m_i = -(dvx, dvy) - dw x p_i``; the least-squares fit over the feet (two or more, spread
  over the body) gives the error, with no velocity sensor and no gyro;
* integrates it into a correction ``u <- u - gain * error * dt`` (m/s, m/s, rad/s), each
  component clipped to ``limit_linear`` / ``limit_yaw``; while the plan's twist is zero
  (standing) the correction decays with ``decay_time`` and is not updated;
* adds the correction to the support feet's twist: each support foot's offset ``o_i`` (body
  x, y) moves at ``-(u_x, u_y) - u_w x (p_i + o_i)``, clipped to ``offset_limit``; a swing
  takes its lift-off offset back to 0 on the smoothstep of its phase, so every foot lands on
  its planned foothold and the plan's reach checks hold within ``offset_limit``.

The corrected plan row (positions and velocities of x and y) is what the rest of the body layer
reads. Pure numpy (:class:`VelocityFeedback`, the oracle); the compiled loop runs
:func:`hexapod_env.compiled.body_layer.velocity_feedback_tick`, and the tests compare the two.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hexapod_env import layout
from hexapod_env.landing import smoothstep
from hexapod_env.settings import check_number

__all__ = [
    "VELOCITY_FEEDBACK_STATE",
    "VelocityFeedback",
    "VelocityFeedbackParams",
    "load_state",
    "pack_config",
    "store_state",
    "twist_error",
]

MIN_SPREAD = 1e-4  # m^2: the feet's spread below which the yaw part is not fitted


@dataclass(frozen=True)
class VelocityFeedbackParams:
    """The loop's constants.

    Attributes:
        gain: 1/s, the correction's rate per unit of twist error (the loop's bandwidth).
        limit_linear: m/s, the largest correction of vx and of vy.
        limit_yaw: rad/s, the largest correction of the yaw rate.
        offset_limit: m, the largest offset of a support foot from its plan (x and y each).
        contact_force: N, the force reading from which a support foot counts for odometry.
        decay_time: s, the time constant with which the correction returns to 0 while the plan
            stands still.
    """

    gain: float = 1.0
    limit_linear: float = 0.05
    limit_yaw: float = 0.1
    offset_limit: float = 0.03
    contact_force: float = 10.0
    decay_time: float = 0.5

    def __post_init__(self) -> None:
        for name, hi in (
            ("gain", 100.0),
            ("limit_linear", 1.0),
            ("limit_yaw", 2.0),
            ("offset_limit", 0.2),
            ("contact_force", 1000.0),
        ):
            check_number(f"VelocityFeedbackParams.{name}", getattr(self, name), 0.0, False, hi)
        check_number("VelocityFeedbackParams.decay_time", self.decay_time, 0.0, True, 100.0)


def twist_error(mismatch: np.ndarray, foot_xy: np.ndarray) -> np.ndarray | None:
    """The body twist error (dvx, dvy, dw) (m/s, m/s, rad/s) whose ground velocity
    ``-(dvx, dvy) - dw x p_i`` fits the feet's velocity ``mismatch`` (n, 2) at ``foot_xy``
    (n, 2) (body frame) best in least squares; dw 0 when the feet are not spread
    (``MIN_SPREAD``); None for no foot."""
    m = np.asarray(mismatch, float).reshape(-1, 2)
    p = np.asarray(foot_xy, float).reshape(-1, 2)
    if len(m) == 0:
        return None
    mean_m, mean_p = m.mean(axis=0), p.mean(axis=0)
    dm, dp = m - mean_m, p - mean_p
    spread = float((dp**2).sum())
    dw = (
        float((dm[:, 0] * dp[:, 1] - dm[:, 1] * dp[:, 0]).sum() / spread)
        if spread > MIN_SPREAD
        else 0.0
    )
    # m_x = -dvx + dw y, m_y = -dvy - dw x, at the means
    return np.array([-mean_m[0] + dw * mean_p[1], -mean_m[1] - dw * mean_p[0], dw])


class VelocityFeedback:
    """The loop over ``n_legs`` feet. State: ``correction`` (3,) (m/s, m/s, rad/s), ``offset``
    (n_legs, 2) and ``lift`` (n_legs, 2) (m, body x and y: each foot's offset from the plan and
    its value at the last support tick)."""

    def __init__(
        self,
        params: VelocityFeedbackParams,
        dt: float,
        swing_fraction: float,
        swing_time: float,
        n_legs: int = 6,
    ):
        self.params = params
        self.dt = float(dt)
        self.swing_fraction = float(swing_fraction)
        self.swing_time = float(swing_time)
        self.correction = np.zeros(3)
        self.offset = np.zeros((n_legs, 2))
        self.lift = np.zeros((n_legs, 2))

    def update(
        self,
        stance: np.ndarray,
        cycle: np.ndarray,
        force: np.ndarray,
        plan_xy: np.ndarray,
        plan_vel_xy: np.ndarray,
        foot_vel_xy: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray]:
        """One tick: the offsets (n_legs, 2) and their rates (n_legs, 2) (body x, y) from the
        planned support (bool), cycle phase, the force readings (N), the planned foot positions
        and velocities and the measured foot velocities (body frame, x and y)."""
        p = self.params
        stance = np.asarray(stance, bool)
        plan_xy = np.asarray(plan_xy, float)
        plan_vel = np.asarray(plan_vel_xy, float)
        on = stance & (np.asarray(force, float) > p.contact_force)
        walking = bool(np.any(np.abs(plan_vel[stance]) > 1e-9)) if stance.any() else True
        u = self.correction
        if walking:
            error = twist_error((np.asarray(foot_vel_xy, float) - plan_vel)[on], plan_xy[on])
            if error is not None and on.sum() >= 2:
                u = u - p.gain * error * self.dt
                lim = np.array([p.limit_linear, p.limit_linear, p.limit_yaw])
                u = np.clip(u, -lim, lim)
        else:
            u = u * math.exp(-self.dt / p.decay_time)
        self.correction = u
        # the support feet's offsets follow the correction; a swing takes its lift-off offset
        # back to 0 on the smoothstep of its phase
        at = plan_xy + self.offset
        rate_stance = np.stack([-u[0] + u[2] * at[:, 1], -u[1] - u[2] * at[:, 0]], axis=1)
        s = np.minimum(np.asarray(cycle, float) / self.swing_fraction, 1.0)
        b, db, _ = smoothstep(s)
        stance_offset = np.clip(
            self.offset + rate_stance * self.dt, -p.offset_limit, p.offset_limit
        )
        swing_offset = self.lift * (1.0 - b)[:, None]
        swing_rate = -self.lift * (db / self.swing_time)[:, None]
        offset = np.where(stance[:, None], stance_offset, swing_offset)
        rate = np.where(stance[:, None], rate_stance, swing_rate)
        self.lift = np.where(stance[:, None], offset, self.lift)
        self.offset = offset
        return offset, rate


# VelocityFeedback attribute -> its body state columns (``BS_VF_*``)
VELOCITY_FEEDBACK_STATE = {"correction": "vf_correction", "offset": "vf_offset", "lift": "vf_lift"}


def pack_config(body_cfg: np.ndarray, params: VelocityFeedbackParams, dt: float) -> None:
    """Write ``params`` into the compiled loop's body config (``BC_*``) and switch it on; the
    walk's own columns (``BC_SWING_FRACTION``, ``BC_SWING_TIME``) are set per plan."""
    body_cfg[layout.BC_VELOCITY_FEEDBACK] = 1.0
    for col, value in (
        (layout.BC_VF_GAIN, params.gain),
        (layout.BC_VF_LIMIT_LINEAR, params.limit_linear),
        (layout.BC_VF_LIMIT_YAW, params.limit_yaw),
        (layout.BC_VF_OFFSET_LIMIT, params.offset_limit),
        (layout.BC_VF_CONTACT_FORCE, params.contact_force),
        (layout.BC_VF_DECAY, math.exp(-dt / params.decay_time)),
    ):
        body_cfg[col] = value


def store_state(loop: VelocityFeedback, body_state: np.ndarray) -> None:
    """``loop``'s arrays into the body state's columns."""
    for name, column in VELOCITY_FEEDBACK_STATE.items():
        body_state[layout.BODY_STATE.slice(column)] = getattr(loop, name).ravel()


def load_state(loop: VelocityFeedback, body_state: np.ndarray) -> None:
    """The body state's columns into ``loop``'s arrays (after compiled ticks)."""
    for name, column in VELOCITY_FEEDBACK_STATE.items():
        shape = getattr(loop, name).shape
        setattr(loop, name, body_state[layout.BODY_STATE.slice(column)].reshape(shape).copy())
