"""The hexapod's posture loop: body height, roll and pitch held by shifting the feet.

A PI(D) on the torso height (from the stance feet) and on roll and pitch (from the IMU) that
shifts each foot along its leg's z, so the torso stays level at its nominal height. Pure numpy;
:func:`hexapod_env.compiled.body_layer.posture_tick` is its compiled twin in the 1 kHz loop.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from hexapod_env.body_frames import N_LEGS

__all__ = ["PostureController", "PostureParams"]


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
